#include "stages/solve.hpp"

#include <fmt/core.h>

#include <stdexcept>

#include "planner/planner.hpp"
#include "planner/search/registry.hpp"
#include "planner/validator.hpp"  // operator_names
#include "stages/ordered_parallel_map.hpp"

namespace explica::stages {

planner::Task load_problem_task(const formats::Problem& problem) {
  try {
    return planner::load_task(problem.domain_pddl, problem.problem_id + "/domain.pddl", problem.problem_pddl,
                              problem.problem_id + "/problem.pddl");
  } catch (const planner::PddlError& e) {
    throw std::runtime_error("problem " + problem.problem_id + ": " + e.what());
  }
}

std::string limit_setting(const planner::SearchResult& result, const planner::SearchLimits& limits) {
  const std::string& why = result.limit_reached;
  if (why == "expansions") return "max_expansions = " + std::to_string(limits.max_expansions);
  if (why == "evaluations") return "max_evaluations = " + std::to_string(limits.max_evaluations);
  if (why == "memory") return "memory_mb = " + std::to_string(limits.memory_mb);
  if (why == "time") return fmt::format("time_limit = {:g} s", limits.time_seconds);
  return "a limit (" + (why.empty() ? std::string("unknown") : why) + ")";
}

void record_search_result(const planner::Task& task, const planner::SearchResult& result,
                          const planner::SearchLimits& limits, bool record_wall_time, formats::Plan& plan) {
  plan.status = planner::to_string(result.status);
  if (result.status == planner::SearchStatus::limit)
    plan.problem.attributes.push_back({std::string(kSearchLimitAttribute), limit_setting(result, limits)});
  if (result.status == planner::SearchStatus::solved) {
    plan.actions = planner::operator_names(task, result.plan);
    plan.cost = static_cast<double>(result.cost);
  }
  plan.statistics.expansions = result.counters.expansions;
  plan.statistics.evaluations = result.counters.evaluations;
  plan.statistics.generated = result.counters.generated;
  if (record_wall_time) plan.statistics.wall_seconds = result.counters.wall_seconds;
}

formats::Plan solve_problem(const formats::Problem& problem, const SolveParameters& parameters) {
  planner::PlannerConfig config;
  config.search = parameters.search;
  config.heuristic = parameters.heuristic;
  config.limits = parameters.limits;
  config.techniques = parameters.techniques;
  formats::Plan plan;
  plan.plan_id = problem.problem_id + "/" + config.name();
  plan.problem = problem;
  plan.planner = config.name();
  const planner::Task task = load_problem_task(problem);
  if (parameters.public_goal) config.goal = task.make_goal(problem.public_goal);
  record_search_result(task, planner::solve_task(task, config), config.limits, parameters.record_wall_time, plan);
  return plan;
}

void solve(formats::RecordSource<formats::Problem>& problems, formats::RecordSink<formats::Plan>& plans,
           const SolveParameters& parameters) {
  if (!planner::find_search(parameters.search))
    throw std::invalid_argument("unknown search '" + parameters.search + "' (expected " +
                                planner::spelled_list(planner::search_names()) + ")");
  ordered_parallel_map(problems, plans, parameters.threads,
                       [&](const formats::Problem& problem) { return solve_problem(problem, parameters); });
  plans.close();
}

}  // namespace explica::stages
