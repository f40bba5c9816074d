#include "planner/validator.hpp"

#include <sstream>
#include <stdexcept>

namespace explica::planner {

namespace {

std::vector<std::string> split_step(const std::string& normalized) {
  std::vector<std::string> tokens;
  std::string inner = normalized;
  if (inner.size() >= 2 && inner.front() == '(' && inner.back() == ')') inner = inner.substr(1, inner.size() - 2);
  std::istringstream in(inner);
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

// Truth of a ground atom in `s`: static facts hold everywhere, unknown fluent atoms are unreachable.
bool holds(const Task& task, const std::string& atom, const State& s) {
  if (auto f = task.find_fact(atom)) return s.test(*f);
  return task.is_static_fact(atom);
}

std::string literal_name(const std::string& atom, bool negated) { return negated ? "(not " + atom + ")" : atom; }

}  // namespace

std::string explain_inapplicable(const Task& task, const std::string& step, const State& s) {
  const std::string normalized = Task::normalize_name(step);
  if (auto o = task.find_operator(normalized); o && task.applicable(*o, s)) return {};
  auto tokens = split_step(normalized);
  if (tokens.empty()) return "empty step";
  const Domain& d = task.domain();
  const ActionSchema* schema = nullptr;
  for (const auto& a : d.actions)
    if (a.name == tokens[0]) schema = &a;
  if (!schema) return "unknown action '" + tokens[0] + "'";
  const std::size_t given = tokens.size() - 1;
  if (given != schema->parameters.size())
    return "action '" + schema->name + "' takes " + std::to_string(schema->parameters.size()) + " parameters, the step gives " +
           std::to_string(given);
  std::vector<std::string> args(tokens.begin() + 1, tokens.end());
  for (std::size_t k = 0; k < args.size(); ++k) {
    const TypedName* object = nullptr;
    for (const auto& o : task.problem().objects)
      if (o.name == args[k]) object = &o;
    if (!object) return "undefined object '" + args[k] + "'";
    const auto& param = schema->parameters[k];
    if (!d.is_subtype(object->type, param.type))
      return "object '" + args[k] + "' of type " + object->type + " is not a " + param.type + " (parameter " + param.name + ")";
  }
  for (const auto& lit : schema->precondition) {
    std::vector<std::string> values;
    for (const auto& t : lit.atom.args) values.push_back(t.parameter >= 0 ? args[static_cast<std::size_t>(t.parameter)] : t.constant);
    bool truth;
    std::string atom;
    if (lit.atom.predicate == "=") {
      truth = values[0] == values[1];
      atom = format_atom("=", values);
    } else {
      atom = format_atom(lit.atom.predicate, values);
      truth = holds(task, atom, s);
    }
    if (truth == lit.negated) return "precondition " + literal_name(atom, lit.negated) + " does not hold";
  }
  return "no precondition fails, but the operator was pruned by grounding";  // cannot happen for sound grounding
}

PlanValidation validate_plan(const Task& task, const std::vector<std::string>& steps) {
  PlanValidation v;
  State s = task.initial_state();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    auto o = task.find_operator(steps[i]);
    if (!o || !task.applicable(*o, s)) {
      v.failing_step = i;
      v.failing_action = Task::normalize_name(steps[i]);
      v.failed_precondition = explain_inapplicable(task, steps[i], s);
      v.reason = "step " + std::to_string(i + 1) + " " + v.failing_action + ": " + v.failed_precondition;
      return v;
    }
    v.operators.push_back(*o);
    v.cost += task.op(*o).cost;
    task.apply_in_place(*o, s);
  }
  const Goal& goal = task.goal();
  for (FactId f : goal.facts)
    if (!s.test(f)) v.unmet_goals.push_back(task.fact_name(f));
  for (FactId f : goal.negated)
    if (s.test(f)) v.unmet_goals.push_back(literal_name(task.fact_name(f), true));
  v.unmet_goals.insert(v.unmet_goals.end(), goal.impossible_atoms.begin(), goal.impossible_atoms.end());
  if (!v.unmet_goals.empty()) {
    v.reason = "goal not reached after " + std::to_string(steps.size()) + " steps: unmet";
    for (const auto& g : v.unmet_goals) v.reason += " " + g;
    return v;
  }
  v.valid = true;
  v.reason = "valid";
  return v;
}

std::vector<State> simulate(const Task& task, const std::vector<OperatorId>& plan) {
  std::vector<State> trajectory{task.initial_state()};
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (!task.applicable(plan[i], trajectory.back()))
      throw std::invalid_argument("step " + std::to_string(i + 1) + " " + task.op(plan[i]).name + " is not applicable");
    trajectory.push_back(task.successor(plan[i], trajectory.back()));
  }
  return trajectory;
}

std::vector<std::string> operator_names(const Task& task, const std::vector<OperatorId>& plan) {
  std::vector<std::string> names;
  names.reserve(plan.size());
  for (OperatorId o : plan) names.push_back(task.op(o).name);
  return names;
}

std::int64_t plan_cost(const Task& task, const std::vector<OperatorId>& plan) {
  std::int64_t c = 0;
  for (OperatorId o : plan) c += task.op(o).cost;
  return c;
}

}  // namespace explica::planner
