#include "stages/solve.hpp"
#include "stages/ordered_parallel_map.hpp"

#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "planner/planner.hpp"
#include "planner/validator.hpp"

namespace explica::stages {

formats::Plan solve_problem(const formats::Problem& problem, const SolveParameters& parameters) {
  planner::PlannerConfig config;
  config.search = parameters.search;
  config.heuristic = parameters.heuristic;
  config.limits = parameters.limits;
  formats::Plan plan;
  plan.plan_id = problem.problem_id + "/" + config.name();
  plan.problem = problem;
  plan.planner = config.name();
  std::optional<planner::Task> task;
  try {
    task = planner::load_task(problem.domain_pddl, problem.problem_id + "/domain.pddl", problem.problem_pddl,
                              problem.problem_id + "/problem.pddl");
  } catch (const planner::PddlError& e) {
    throw std::runtime_error("problem " + problem.problem_id + ": " + e.what());
  }
  if (parameters.public_goal) config.goal = task->make_goal(problem.public_goal);
  planner::SearchResult r = planner::solve_task(*task, config);
  plan.status = planner::to_string(r.status);
  if (r.status == planner::SearchStatus::solved) {
    plan.actions = planner::operator_names(*task, r.plan);
    plan.cost = static_cast<double>(r.cost);
  }
  plan.statistics.expansions = r.counters.expansions;
  plan.statistics.evaluations = r.counters.evaluations;
  plan.statistics.generated = r.counters.generated;
  if (parameters.record_wall_time) plan.statistics.wall_seconds = r.counters.wall_seconds;
  return plan;
}

void solve(formats::RecordSource<formats::Problem>& problems, formats::RecordSink<formats::Plan>& plans,
           const SolveParameters& parameters) {
  if (parameters.search != "ff" && parameters.search != "gbfs" && parameters.search != "astar")
    throw std::invalid_argument("unknown search '" + parameters.search + "' (expected ff, gbfs or astar)");
  ordered_parallel_map(problems, plans, parameters.threads,
                       [&](const formats::Problem& problem) { return solve_problem(problem, parameters); });
  plans.close();
}

}  // namespace explica::stages
