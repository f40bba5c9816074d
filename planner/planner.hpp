#pragma once
// One call for the standard configurations (what `explica plan` and the solve stage run): a
// search of search/registry.hpp (ff, gbfs, astar) with a heuristic of it (ff, add, max, lmcut,
// blind); "" takes the search's default.
#include <optional>
#include <string>

#include "planner/search/search.hpp"

namespace explica::planner {

struct PlannerConfig {
  std::string search = "ff";  // a name of search_registry()
  std::string heuristic;      // a name of heuristic_registry(); "" = the search's default
  SearchLimits limits;
  FfTechniques techniques;    // for the searches whose entry says ff_techniques (ff)
  std::optional<Goal> goal;   // plan for this goal instead of the task's

  // Stable name of the configuration, e.g. "ff", "gbfs-ff", "astar-lmcut", "ff-no-agenda" (used in
  // plan ids).
  std::string name() const;
};

// Throws std::invalid_argument for an unknown search or heuristic name.
SearchResult solve_task(const Task& task, const PlannerConfig& config);

}  // namespace explica::planner
