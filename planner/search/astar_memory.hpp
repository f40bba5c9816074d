#pragma once
// What A*'s tables hold at the end of a search (issue 17: bytes per state beside Fast Downward's).
// Kept out of search.hpp so that the figure costs no rebuild of the search's many users.
#include <cstdint>

#include "planner/search/search.hpp"

namespace explica::planner {

struct AstarMemory {
  std::uint64_t states = 0;          // states in the registry (each evaluated once)
  std::uint64_t registry_bytes = 0;  // packed states and the hash table
  std::uint64_t search_bytes = 0;    // registry, per-state search information and open list
};

// astar() of search.hpp that also reports its memory.
SearchResult astar(const Task& task, Evaluator& evaluator, const AstarOptions& options, AstarMemory& memory);

}  // namespace explica::planner
