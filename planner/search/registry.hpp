#pragma once
// The one list of the planner's searches and heuristics (as Fast Downward's plugins register each
// search once).  Everything that names a search or a heuristic reads it: planner::solve_task and
// make_evaluator (planner.hpp, evaluator.hpp), the solve and candidates stages' checks, the stage parameter tables and
// `explica plan`'s flags and help text (pipelines/), the Python module.  A search that needs more
// than a task and an evaluator (FF-EXPD needs a CRF model) is added by the layer that owns it on
// top of this list (stages/search_catalog.hpp), which every consumer of all searches reads.
//
// Adding a search or a heuristic is one entry in registry.cpp (docs/extending.md, "Adding
// a search"); tests/pipelines/search_registry_test.cpp fails when a consumer misses one.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "planner/search/search.hpp"

namespace explica::planner {

struct HeuristicEntry {
  std::string_view name;     // "lmcut"
  std::string_view summary;  // one line for help texts
  std::unique_ptr<Evaluator> (*make)(const Task& task, std::optional<Goal> goal);
};

struct SearchEntry {
  std::string_view name;               // "ff": PlannerConfig::search, flag and parameter value
  std::string_view summary;            // one line for help texts
  std::string_view default_heuristic;  // the heuristic when PlannerConfig::heuristic is ""
  bool ff_techniques;                  // FfTechniques (goal agenda, added-goal deletion) apply
  // Runs the search on `task` with `evaluator` (made from the configuration's heuristic).
  SearchResult (*run)(const Task& task, Evaluator& evaluator, const SearchLimits& limits, const FfTechniques& techniques);
  // The evaluator for `heuristic`, when the search makes its own (nullptr: the heuristic's entry).
  std::unique_ptr<Evaluator> (*evaluator)(const Task& task, std::string_view heuristic) = nullptr;
};

const std::vector<SearchEntry>& search_registry();
const std::vector<HeuristicEntry>& heuristic_registry();
// nullptr for an unknown name.
const SearchEntry* find_search(std::string_view name);
const HeuristicEntry* find_heuristic(std::string_view name);
std::vector<std::string> search_names();
std::vector<std::string> heuristic_names();
// "ff, gbfs or astar": names for a message or help text.
std::string spelled_list(const std::vector<std::string>& names, std::string_view last = "or");

}  // namespace explica::planner
