#pragma once
// One call for the standard configurations (what `explica plan` and the solve stage run):
//   "ff"     FF: enforced hill climbing with h_FF and helpful actions, best-first fallback
//   "gbfs"   Fast Downward's eager GBFS with h_FF and preferred operators
//   "astar"  A* with LM-cut: cost-optimal
// The heuristic can be replaced (ff, add, max, lmcut, blind); "" takes the search's default.
#include <optional>
#include <string>

#include "planner/search/search.hpp"

namespace explica::planner {

struct PlannerConfig {
  std::string search = "ff";  // ff | gbfs | astar
  std::string heuristic;      // "" = ff for ff/gbfs, lmcut for astar
  SearchLimits limits;
  std::optional<Goal> goal;   // plan for this goal instead of the task's

  // Stable name of the configuration, e.g. "ff", "gbfs-ff", "astar-lmcut" (used in plan ids).
  std::string name() const;
};

// Throws std::invalid_argument for an unknown search or heuristic name.
SearchResult solve_task(const Task& task, const PlannerConfig& config);

}  // namespace explica::planner
