// The causal simulated human (causal_labeler.hpp has the rules).
#include "stages/causal_labeler.hpp"

#include <algorithm>
#include <stdexcept>

#include "planner/causal_links.hpp"
#include "planner/validator.hpp"
#include "stages/measures/label_measures.hpp"

namespace explica::stages {

std::vector<formats::StepLabel> causal_labels(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                                              const std::vector<std::string>& public_goal, const TaskSet& tasks) {
  const planner::Goal goal = task.make_goal(public_goal);
  const planner::CausalStructure cs = planner::causal_structure(task, plan, goal);
  // The task of each goal fact, looked up once.
  std::vector<std::size_t> task_of(task.num_facts(), TaskSet::npos);
  for (planner::FactId g : goal.facts) task_of[static_cast<std::size_t>(g)] = tasks.task_of_atom(task.fact_name(g));

  std::vector<formats::StepLabel> labels(plan.size() + 1);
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
  return labels;
}

std::vector<formats::StepLabel> causal_labels(const planner::Task& task, const formats::Plan& plan,
                                              const TaskSet& tasks) {
  const auto validation = planner::validate_plan(task, plan.actions);
  if (validation.operators.size() != plan.actions.size())
    throw std::invalid_argument("plan '" + plan.plan_id + "': " + validation.reason);
  return causal_labels(task, validation.operators, plan.problem.public_goal, tasks);
}

}  // namespace explica::stages
