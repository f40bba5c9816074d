// The causal simulated human (causal_labeler.hpp has the rules).
#include "stages/causal_labeler.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "planner/causal_links.hpp"
#include "planner/state.hpp"
#include "planner/validator.hpp"
#include "stages/measures/label_measures.hpp"

namespace explica::stages {

namespace {

// The detour steps of a plan (causal_labeler.hpp).
std::vector<char> detour_steps(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                               const std::vector<planner::State>& states) {  // s_0 .. s_N
  const std::size_t n = plan.size();
  std::vector<char> detour(n, 0);
  // Loops of states: the first time each state was seen; a state met again closes a loop.
  std::unordered_map<planner::State, std::size_t, planner::StateHash> first_seen;
  for (std::size_t t = 0; t <= n; ++t) {
    const auto [it, added] = first_seen.emplace(states[t], t);
    if (!added)
      for (std::size_t j = it->second; j < t; ++j) detour[j] = 1;  // steps a_{first+1}..a_t
  }
  // Undone before use.
  for (std::size_t i = 0; i < n; ++i) {
    const planner::Operator& a = task.op(plan[i]);
    std::vector<planner::FactId> gained;
    for (auto f : a.add)
      if (!states[i].test(f)) gained.push_back(f);
    if (gained.empty() && a.del.empty()) continue;
    for (std::size_t k = i + 1; k < n; ++k) {
      const planner::Operator& b = task.op(plan[k]);
      const auto has = [](const std::vector<planner::FactId>& v, planner::FactId f) {
        return std::binary_search(v.begin(), v.end(), f);
      };
      const bool undoes = std::all_of(gained.begin(), gained.end(), [&](auto f) { return has(b.del, f) && !has(b.add, f); }) &&
                          std::all_of(a.del.begin(), a.del.end(), [&](auto f) { return has(b.add, f); });
      if (undoes) {
        detour[i] = detour[k] = 1;
        break;
      }
      // A step in between uses what a_i gained: a_i served it.
      if (std::any_of(gained.begin(), gained.end(), [&](auto f) { return has(b.pre, f); })) break;
    }
  }
  return detour;
}

// The switch steps (causal_labeler.hpp): `labels` a_0..a_N, `states` s_0..s_N, `atoms_of[t]`
// the goal facts of task t.
std::vector<char> switch_steps(const std::vector<formats::StepLabel>& labels, const std::vector<planner::State>& states,
                               const std::vector<std::vector<planner::FactId>>& atoms_of, const TaskSet& tasks) {
  const std::size_t n = labels.size() - 1;
  std::vector<char> switched(n, 0);
  std::vector<std::size_t> active;  // task indexes of the active label
  auto index_of = [&](const std::string& name) {
    const auto it = std::find(tasks.names.begin(), tasks.names.end(), name);
    return it == tasks.names.end() ? TaskSet::npos : static_cast<std::size_t>(it - tasks.names.begin());
  };
  auto finished = [&](const std::vector<std::size_t>& set, const planner::State& s) {
    for (std::size_t t : set)
      if (t < atoms_of.size())
        for (auto f : atoms_of[t])
          if (!s.test(f)) return false;
    return true;
  };
  for (std::size_t j = 0; j < n; ++j) {
    std::vector<std::size_t> label;
    for (const auto& name : labels[j + 1].current)
      if (const std::size_t t = index_of(name); t != TaskSet::npos) label.push_back(t);
    if (label.empty()) continue;
    if (active.empty() || finished(active, states[j])) {
      active = label;
      continue;
    }
    const bool overlaps = std::any_of(label.begin(), label.end(),
                                      [&](std::size_t t) { return std::find(active.begin(), active.end(), t) != active.end(); });
    if (!overlaps) switched[j] = 1;
  }
  return switched;
}

}  // namespace

std::vector<formats::StepLabel> causal_labels(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                                              const std::vector<std::string>& public_goal, const TaskSet& tasks) {
  return causal_reading(task, plan, public_goal, tasks).labels;
}

CausalReading causal_reading(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                             const std::vector<std::string>& public_goal, const TaskSet& tasks) {
  const planner::Goal goal = task.make_goal(public_goal);
  const planner::CausalStructure cs = planner::causal_structure(task, plan, goal);
  // The task of each goal fact, looked up once.
  std::vector<std::size_t> task_of(task.num_facts(), TaskSet::npos);
  for (planner::FactId g : goal.facts) task_of[static_cast<std::size_t>(g)] = tasks.task_of_atom(task.fact_name(g));

  CausalReading reading;
  reading.distance.assign(plan.size(), 0);
  std::vector<formats::StepLabel>& labels = reading.labels;
  labels.resize(plan.size() + 1);
  labels[0].current = {std::string(measures::kStartLabel)};
  for (std::size_t j = 0; j < plan.size(); ++j) {
    const planner::GoalSupport* best = nullptr;
    std::size_t best_task = TaskSet::npos;
    for (const auto& s : cs.goals[j]) {
      const std::size_t t = task_of[static_cast<std::size_t>(s.goal)];
      if (t == TaskSet::npos) continue;
      const bool better = !best || s.distance < best->distance ||
                          (s.distance == best->distance && (s.via < best->via || (s.via == best->via && t < best_task)));
      if (better) best = &s, best_task = t;
    }
    auto& current = labels[j + 1].current;
    if (!best) continue;
    reading.distance[j] = best->distance;
    if (!tasks.sets) {
      current = {tasks.names[best_task]};
      continue;
    }
    std::vector<std::size_t> chosen;
    for (const auto& s : cs.goals[j]) {
      const std::size_t t = task_of[static_cast<std::size_t>(s.goal)];
      if (t != TaskSet::npos && s.distance == best->distance) chosen.push_back(t);
    }
    std::sort(chosen.begin(), chosen.end());
    chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
    for (std::size_t t : chosen) current.push_back(tasks.names[t]);
  }
  for (std::size_t i = 0; i + 1 < labels.size(); ++i) labels[i].next = labels[i + 1].current;
  const std::vector<planner::State> states = planner::simulate(task, plan);
  reading.detour = detour_steps(task, plan, states);
  std::vector<std::vector<planner::FactId>> atoms_of(tasks.names.size());
  for (planner::FactId g : goal.facts)
    if (const std::size_t t = task_of[static_cast<std::size_t>(g)]; t != TaskSet::npos) atoms_of[t].push_back(g);
  reading.switched = switch_steps(labels, states, atoms_of, tasks);
  return reading;
}

std::vector<formats::StepLabel> deviated_labels(const CausalReading& reading, std::size_t horizon, bool detours,
                                                bool switches) {
  std::vector<formats::StepLabel> labels = reading.labels;
  bool changed = false;
  for (std::size_t j = 0; j < reading.distance.size(); ++j) {
    const bool far = horizon > 0 && reading.distance[j] > horizon;
    const bool away = detours && reading.detour[j];
    const bool turned = switches && reading.switched[j];
    if ((far || away || turned) && !labels[j + 1].current.empty()) labels[j + 1].current.clear(), changed = true;
  }
  if (changed)
    for (std::size_t i = 0; i + 1 < labels.size(); ++i) labels[i].next = labels[i + 1].current;
  return labels;
}

std::vector<formats::StepLabel> causal_labels(const planner::Task& task, const formats::Plan& plan,
                                              const TaskSet& tasks) {
  const auto validation = planner::validate_plan(task, plan.actions);
  if (validation.operators.size() != plan.actions.size())
    throw std::invalid_argument("plan '" + plan.plan_id + "': " + validation.reason);
  return causal_labels(task, validation.operators, plan.problem.public_goal, tasks);
}

CausalReading causal_reading(const planner::Task& task, const formats::Plan& plan, const TaskSet& tasks) {
  const auto validation = planner::validate_plan(task, plan.actions);
  if (validation.operators.size() != plan.actions.size())
    throw std::invalid_argument("plan '" + plan.plan_id + "': " + validation.reason);
  return causal_reading(task, validation.operators, plan.problem.public_goal, tasks);
}

}  // namespace explica::stages
