#include "planner/planner.hpp"

#include <stdexcept>

#include "planner/search/registry.hpp"

namespace explica::planner {

namespace {

const SearchEntry& search_of(const std::string& name) {
  const SearchEntry* s = find_search(name);
  if (!s) throw std::invalid_argument("unknown search '" + name + "' (expected " + spelled_list(search_names()) + ")");
  return *s;
}

}  // namespace

std::string PlannerConfig::name() const {
  const SearchEntry* s = find_search(search);
  const std::string h = !heuristic.empty() ? heuristic : s ? std::string(s->default_heuristic) : std::string();
  std::string out = search == "ff" && h == "ff" ? "ff" : search + "-" + h;
  if (s && s->ff_techniques) {
    if (!techniques.goal_agenda) out += "-no-agenda";
    if (!techniques.added_goal_deletion) out += "-no-goal-deletion";
  }
  return out;
}

SearchResult solve_task(const Task& task, const PlannerConfig& config) {
  const SearchEntry& search = search_of(config.search);
  const std::string h = config.heuristic.empty() ? std::string(search.default_heuristic) : config.heuristic;
  if (!find_heuristic(h))
    throw std::invalid_argument("unknown heuristic '" + h + "' (expected " + spelled_list(heuristic_names()) + ")");
  if (config.goal) {
    PlannerConfig own_goal = config;
    own_goal.goal.reset();
    return solve_task(task.with_goal(*config.goal), own_goal);
  }
  auto evaluator = search.evaluator ? search.evaluator(task, h) : make_evaluator(h, task);
  return search.run(task, *evaluator, config.limits, config.techniques);
}

}  // namespace explica::planner
