#include "planner/planner.hpp"

#include <stdexcept>

namespace explica::planner {

namespace {
std::string default_heuristic(const std::string& search) { return search == "astar" ? "lmcut" : "ff"; }
}  // namespace

std::string PlannerConfig::name() const {
  const std::string h = heuristic.empty() ? default_heuristic(search) : heuristic;
  if (search == "ff" && h == "ff") return "ff";
  return search + "-" + h;
}

SearchResult solve_task(const Task& task, const PlannerConfig& config) {
  if (config.search != "ff" && config.search != "gbfs" && config.search != "astar")
    throw std::invalid_argument("unknown search '" + config.search + "' (expected ff, gbfs or astar)");
  const std::string h = config.heuristic.empty() ? default_heuristic(config.search) : config.heuristic;
  if (config.goal) {
    PlannerConfig own_goal = config;
    own_goal.goal.reset();
    return solve_task(task.with_goal(*config.goal), own_goal);
  }
  auto evaluator = config.search == "ff" && h == "ff" && task.unit_cost()
                       ? std::make_unique<FfEvaluator>(task, std::nullopt, FfEvaluator::Extraction::layered)
                       : make_evaluator(h, task);
  if (config.search == "ff") {
    EhcOptions o;
    o.limits = config.limits;
    return enforced_hill_climbing(task, *evaluator, o);
  }
  if (config.search == "gbfs") {
    GbfsOptions o;
    o.limits = config.limits;
    return greedy_best_first(task, *evaluator, o);
  }
  AstarOptions o;
  o.limits = config.limits;
  return astar(task, *evaluator, o);
}

}  // namespace explica::planner
