#include "stages/plan_features.hpp"

#include <algorithm>
#include <stdexcept>

namespace explica::stages {
namespace {

std::vector<std::string_view> split_atom(std::string_view atom) {
  // "(p a b)" -> {"p", "a", "b"}
  std::vector<std::string_view> parts;
  if (atom.size() >= 2 && atom.front() == '(' && atom.back() == ')') atom = atom.substr(1, atom.size() - 2);
  std::size_t i = 0;
  while (i < atom.size()) {
    while (i < atom.size() && atom[i] == ' ') ++i;
    const std::size_t start = i;
    while (i < atom.size() && atom[i] != ' ') ++i;
    if (i > start) parts.push_back(atom.substr(start, i - start));
  }
  return parts;
}

}  // namespace

std::string_view action_name_of(std::string_view ground_action) {
  const auto parts = split_atom(ground_action);
  return parts.empty() ? std::string_view{} : parts.front();
}

FeatureTemplates FeatureTemplates::parse(std::string_view spec) {
  FeatureTemplates t{false, false, false, false, false, false, false, false, false};
  if (spec == "paper") return FeatureTemplates{};
  if (spec == "ours") return FeatureTemplates{true, true, true, true, true, true, true, true, true};
  std::size_t start = 0;
  while (start < spec.size()) {
    auto comma = spec.find(',', start);
    if (comma == std::string_view::npos) comma = spec.size();
    const auto name = spec.substr(start, comma - start);
    if (name == "action") t.action = true;
    else if (name == "action_args") t.action_args = true;
    else if (name == "state") t.state = true;
    else if (name == "added") t.added = true;
    else if (name == "deleted") t.deleted = true;
    else if (name == "lifted") t.lifted = true;
    else if (name == "goal_progress") t.goal_progress = true;
    else if (name == "optimal_progress") t.optimal_progress = true;
    else if (name == "targets") t.targets = true;
    else
      throw std::invalid_argument("unknown feature template '" + std::string(name) +
                                  "' (paper, ours, or a list of: action, action_args, state, added, deleted, lifted, "
                                  "goal_progress, optimal_progress, targets)");
    start = comma + 1;
  }
  return t;
}

std::string FeatureTemplates::spec() const {
  std::string s;
  auto put = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ',';
    s += name;
  };
  put(action, "action");
  put(action_args, "action_args");
  put(state, "state");
  put(added, "added");
  put(deleted, "deleted");
  put(lifted, "lifted");
  put(goal_progress, "goal_progress");
  put(optimal_progress, "optimal_progress");
  put(targets, "targets");
  return s;
}

PlanFeaturizer::PlanFeaturizer(const planner::Task& task, const std::vector<std::string>& public_goal,
                               FeatureTemplates templates)
    : PlanFeaturizer(task, public_goal, templates, SharedTables{}) {}

PlanFeaturizer::PlanFeaturizer(const planner::Task& task, const std::vector<std::string>& public_goal,
                               FeatureTemplates templates, SharedTables shared)
    : task_(task), templates_(templates), public_goal_(task.make_goal(public_goal)),
      exploration_(std::move(shared.exploration)), exact_(std::move(shared.exact)) {
  for (const auto& atom : public_goal) {
    const std::string normalized = planner::Task::normalize_name(atom);  // split_atom views into it
    const auto parts = split_atom(normalized);
    for (std::size_t k = 1; k < parts.size(); ++k) goal_objects_.emplace(parts[k]);
  }
  if (templates_.uses_exploration() && !exploration_) exploration_ = std::make_shared<planner::RelaxedExploration>(task_);
  if (templates_.uses_exact_distances() && !exact_) exact_ = std::make_shared<planner::ExactGoalDistance>(task_, public_goal_);
  if (templates_.targets) {
    schema_of_.resize(task_.num_operators());
    for (std::size_t o = 0; o < task_.num_operators(); ++o) {
      const std::string schema(action_name_of(task_.op(static_cast<planner::OperatorId>(o)).name));
      auto it = std::find(schema_names_.begin(), schema_names_.end(), schema);
      if (it == schema_names_.end()) it = schema_names_.insert(schema_names_.end(), schema);
      schema_of_[o] = static_cast<std::int32_t>(it - schema_names_.begin());
    }
    // A mover's effects feed its own preconditions (navigate adds the at a later navigate needs).
    std::vector<std::vector<char>> adds_by_schema(schema_names_.size(), std::vector<char>(task_.num_facts(), 0));
    achievers_.resize(task_.num_facts());
    for (std::size_t o = 0; o < task_.num_operators(); ++o)
      for (auto f : task_.op(static_cast<planner::OperatorId>(o)).add) {
        adds_by_schema[static_cast<std::size_t>(schema_of_[o])][static_cast<std::size_t>(f)] = 1;
        achievers_[static_cast<std::size_t>(f)].push_back(static_cast<planner::OperatorId>(o));
      }
    schema_is_mover_.assign(schema_names_.size(), 0);
    for (std::size_t o = 0; o < task_.num_operators(); ++o)
      for (auto f : task_.op(static_cast<planner::OperatorId>(o)).pre)
        if (adds_by_schema[static_cast<std::size_t>(schema_of_[o])][static_cast<std::size_t>(f)])
          schema_is_mover_[static_cast<std::size_t>(schema_of_[o])] = 1;
    mover_adds_.assign(task_.num_facts(), 0);
    for (std::size_t k = 0; k < schema_names_.size(); ++k)
      if (schema_is_mover_[k])
        for (std::size_t f = 0; f < task_.num_facts(); ++f) mover_adds_[f] |= adds_by_schema[k][f];
  }
}

std::int64_t PlanFeaturizer::optimal_distance(const planner::State& s) { return exact_->distance(s); }

std::vector<PlanFeaturizer::Target> PlanFeaturizer::targets_of(const planner::State& s) {
  // Backward relevance from the unachieved part of G, through facts false in s.
  std::vector<char> relevant_fact(task_.num_facts(), 0), relevant_op(task_.num_operators(), 0);
  std::vector<planner::FactId> queue;
  for (auto f : public_goal_.facts)
    if (!s.test(f) && !relevant_fact[static_cast<std::size_t>(f)]) {
      relevant_fact[static_cast<std::size_t>(f)] = 1;
      queue.push_back(f);
    }
  while (!queue.empty()) {
    const auto f = queue.back();
    queue.pop_back();
    for (auto o : achievers_[static_cast<std::size_t>(f)]) {
      if (relevant_op[static_cast<std::size_t>(o)]) continue;
      relevant_op[static_cast<std::size_t>(o)] = 1;
      for (auto p : task_.op(o).pre)
        if (!s.test(p) && !relevant_fact[static_cast<std::size_t>(p)]) {
          relevant_fact[static_cast<std::size_t>(p)] = 1;
          queue.push_back(p);
        }
    }
  }
  std::vector<Target> out;
  for (std::size_t o = 0; o < task_.num_operators(); ++o) {
    if (!relevant_op[o] || schema_is_mover_[static_cast<std::size_t>(schema_of_[o])]) continue;
    bool movable = true;
    for (auto p : task_.op(static_cast<planner::OperatorId>(o)).pre)
      if (!s.test(p) && !mover_adds_[static_cast<std::size_t>(p)]) movable = false;
    if (movable) out.push_back(Target{static_cast<planner::OperatorId>(o), 0});
  }
  const auto costs = precondition_costs(s, out);
  for (std::size_t k = 0; k < out.size(); ++k) out[k].cost = costs[k];
  out.erase(std::remove_if(out.begin(), out.end(), [](const Target& t) { return t.cost >= planner::kInfiniteCost; }),
            out.end());
  return out;
}

std::vector<std::int64_t> PlanFeaturizer::precondition_costs(const planner::State& s,
                                                             const std::vector<Target>& targets) {
  planner::Goal needed;
  for (const auto& t : targets)
    for (auto p : task_.op(t.op).pre)
      if (!s.test(p)) needed.facts.push_back(p);
  std::sort(needed.facts.begin(), needed.facts.end());
  needed.facts.erase(std::unique(needed.facts.begin(), needed.facts.end()), needed.facts.end());
  if (!needed.facts.empty()) exploration_->h_add(s, &needed);
  std::vector<std::int64_t> costs;
  costs.reserve(targets.size());
  for (const auto& t : targets) {
    std::int64_t c = 0;
    for (auto p : task_.op(t.op).pre) {
      if (s.test(p)) continue;
      const auto fc = exploration_->fact_cost(p);
      if (fc >= planner::kInfiniteCost) {
        c = planner::kInfiniteCost;
        break;
      }
      c += fc;
    }
    costs.push_back(c);
  }
  return costs;
}

std::string PlanFeaturizer::closest_schema(const std::vector<Target>& targets) const {
  if (targets.empty()) return "none";
  std::int64_t best = planner::kInfiniteCost;
  for (const auto& t : targets) best = std::min(best, t.cost);
  std::int32_t schema = -1;
  for (const auto& t : targets)
    if (t.cost == best) {
      if (schema >= 0 && schema != schema_of_[static_cast<std::size_t>(t.op)]) return "tie";
      schema = schema_of_[static_cast<std::size_t>(t.op)];
    }
  return schema_names_[static_cast<std::size_t>(schema)];
}

std::optional<planner::State> PlanFeaturizer::done_state(const planner::State& s, planner::OperatorId op) {
  // Breadth-first over mover operators, on states projected onto the facts relevant to G.
  constexpr std::size_t kMaxStates = 20000;
  std::vector<planner::State> frontier{exact_->project(s)};
  std::unordered_set<planner::State, planner::StateHash> seen{frontier.front()};
  for (std::size_t i = 0; i < frontier.size() && i < kMaxStates; ++i) {
    if (task_.applicable(op, frontier[i])) return exact_->project(task_.successor(op, frontier[i]));
    for (std::size_t o = 0; o < task_.num_operators(); ++o) {
      if (!schema_is_mover_[static_cast<std::size_t>(schema_of_[o])]) continue;
      const auto m = static_cast<planner::OperatorId>(o);
      if (!task_.applicable(m, frontier[i])) continue;
      auto next = exact_->project(task_.successor(m, frontier[i]));
      if (seen.insert(next).second) frontier.push_back(std::move(next));
    }
  }
  return std::nullopt;
}

void PlanFeaturizer::add_target_features(const planner::State& before, planner::OperatorId op,
                                         const planner::State& after, bool fell, formats::FeatureItem& item) {
  const auto schema = static_cast<std::size_t>(schema_of_[static_cast<std::size_t>(op)]);
  const auto old_targets = targets_of(before);
  const auto new_costs = precondition_costs(after, old_targets);
  std::vector<Target> nearer;
  for (std::size_t k = 0; k < old_targets.size(); ++k)
    if (new_costs[k] < old_targets[k].cost) nearer.push_back(Target{old_targets[k].op, new_costs[k]});
  const std::string near = closest_schema(nearer);
  add(item, "near=" + near);
  add(item, std::string(fell ? "opt=fell" : "opt=not") + "&near=" + near);

  std::string current, next;
  if (!schema_is_mover_[schema]) {
    current = schema_names_[schema];
    next = closest_schema(targets_of(after));
  } else {
    current = near;
    if (near == "none" || near == "tie") {
      next = "none";
    } else {
      std::int64_t best = planner::kInfiniteCost;
      for (const auto& t : nearer) best = std::min(best, t.cost);
      for (const auto& t : nearer) {
        if (t.cost != best || schema_names_[static_cast<std::size_t>(schema_of_[static_cast<std::size_t>(t.op)])] != near)
          continue;
        const auto done = done_state(after, t.op);
        const std::string this_next = done ? closest_schema(targets_of(*done)) : std::string("none");
        if (next.empty()) next = this_next;
        else if (next != this_next) next = "tie";
      }
    }
  }
  add(item, "next=" + next);
  add(item, fell ? "guess=" + current + ">" + next : std::string("guess=none>none"));
  if (fell) add(item, "cur=" + current);
}

void PlanFeaturizer::add(formats::FeatureItem& item, std::string name) const {
  item.attributes.push_back(formats::Attribute{std::move(name), 1.0});
}

std::string PlanFeaturizer::lifted(std::string_view ground_atom) const {
  const auto parts = split_atom(ground_atom);
  std::string out = "(";
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (k) out += ' ';
    if (k == 0) out += parts[k];
    else out += goal_objects_.count(std::string(parts[k])) ? "G" : "*";
  }
  return out + ")";
}

std::int64_t PlanFeaturizer::public_goal_distance(const planner::State& s) {
  if (!exploration_) exploration_ = std::make_shared<planner::RelaxedExploration>(task_);
  return exploration_->h_ff(s, &public_goal_, nullptr, false);
}

void PlanFeaturizer::add_state_features(const planner::State& s, formats::FeatureItem& item) {
  if (!templates_.state && !templates_.lifted) return;
  if (templates_.state) for_each_fact(s, [&](planner::FactId f) { add(item, state_attribute(f)); });
  if (templates_.lifted) {
    std::vector<std::string> lifted_atoms;
    for_each_fact(s, [&](planner::FactId f) { lifted_atoms.push_back("ls=" + lifted(task_.fact_name(f))); });
    std::sort(lifted_atoms.begin(), lifted_atoms.end());
    lifted_atoms.erase(std::unique(lifted_atoms.begin(), lifted_atoms.end()), lifted_atoms.end());
    for (auto& a : lifted_atoms) add(item, std::move(a));
    std::size_t left = 0;
    for (auto f : public_goal_.facts) left += s.test(f) ? 0 : 1;
    add(item, "goals_left=" + std::to_string(left));
  }
}

formats::FeatureItem PlanFeaturizer::start_item(const planner::State& initial) {
  formats::FeatureItem item;
  add(item, "a=START");
  add_state_features(initial, item);
  if (templates_.goal_progress) last_distance_ = public_goal_distance(initial);
  if (templates_.targets) add(item, "next=" + closest_schema(targets_of(initial)));
  return item;
}

formats::FeatureItem PlanFeaturizer::action_only_item(planner::OperatorId op) const {
  formats::FeatureItem item;
  action_only_item(op, item);
  return item;
}

void PlanFeaturizer::action_only_item(planner::OperatorId op, formats::FeatureItem& item) const {
  const std::string& name = task_.op(op).name;
  std::size_t n = 0;
  const auto next = [&](std::string_view prefix) -> std::string& {
    if (item.attributes.size() <= n) item.attributes.emplace_back();
    formats::Attribute& a = item.attributes[n++];
    a.value = 1.0;
    return a.name.assign(prefix);
  };
  if (templates_.action) next("a=").append(action_name_of(name));
  if (templates_.action_args) next("aa=").append(name);
  if (templates_.lifted) next("la=").append(lifted(name));
  item.attributes.resize(n);
  item.label.clear();
}

bool PlanFeaturizer::step_items_decompose() const {
  return !templates_.lifted && !templates_.goal_progress && !templates_.optimal_progress && !templates_.targets;
}

formats::FeatureItem PlanFeaturizer::step_item(const planner::State& before, planner::OperatorId op,
                                               const planner::State& after) {
  formats::FeatureItem item = action_only_item(op);
  const planner::Operator& o = task_.op(op);
  if (templates_.added || templates_.deleted) {
    if (templates_.added)
      for (auto f : o.add)
        if (!before.test(f)) {
          add(item, added_attribute(f));
          if (templates_.lifted) add(item, "ladd=" + lifted(task_.fact_name(f)));
        }
    if (templates_.deleted)
      for (auto f : o.del)
        if (before.test(f) && !after.test(f)) {
          add(item, deleted_attribute(f));
          if (templates_.lifted) add(item, "ldel=" + lifted(task_.fact_name(f)));
        }
  }
  add_state_features(after, item);
  if (templates_.goal_progress) {
    if (last_distance_ < 0) last_distance_ = public_goal_distance(before);
    const std::int64_t now = public_goal_distance(after);
    add(item, now < last_distance_ ? "hff=fell" : now == last_distance_ ? "hff=same" : "hff=rose");
    if (now == 0) add(item, "hff=zero");
    last_distance_ = now;
  }
  if (templates_.uses_exact_distances()) {
    const std::int64_t was = optimal_distance(before), now = optimal_distance(after);
    const bool fell = now < was;
    if (templates_.optimal_progress) {
      const std::string opt = fell ? "opt=fell" : now == was ? "opt=same" : "opt=rose";
      add(item, opt);
      add(item, opt + "&a=" + std::string(action_name_of(o.name)));
    }
    if (templates_.targets) add_target_features(before, op, after, fell, item);
  }
  return item;
}

std::vector<formats::FeatureItem> PlanFeaturizer::featurize(const std::vector<planner::OperatorId>& plan) {
  std::vector<formats::FeatureItem> items;
  items.reserve(plan.size() + 1);
  planner::State s = task_.initial_state();
  items.push_back(start_item(s));
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (!task_.applicable(plan[i], s))
      throw PlanStepError(i + 1, task_.op(plan[i]).name + " is not applicable");
    planner::State next = task_.successor(plan[i], s);
    items.push_back(step_item(s, plan[i], next));
    s = std::move(next);
  }
  return items;
}

std::vector<formats::FeatureItem> PlanFeaturizer::featurize(const std::vector<std::string>& actions) {
  std::vector<planner::OperatorId> plan;
  plan.reserve(actions.size());
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const auto op = task_.find_operator(actions[i]);
    if (!op) throw PlanStepError(i + 1, actions[i] + " is not an action of the task");
    plan.push_back(*op);
  }
  return featurize(plan);
}

}  // namespace explica::stages
