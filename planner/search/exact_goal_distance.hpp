#pragma once
// Exact optimal plan cost from arbitrary states to a goal (e.g. the human's public goal G), for
// features that must follow an optimal-distance rule exactly rather than a heuristic estimate.
//
// States are first projected onto the facts relevant to the goal (goal facts and, backwards, the
// preconditions of operators that add relevant facts): facts such as "visited" in the rover, that
// no relevant operator needs, would otherwise multiply the state space without changing a
// distance.  On a query for an unknown state, the projected space reachable from it is enumerated
// (up to max_states) and costs to the goal come from one backward Dijkstra over it, so a whole
// plan's prefix states are answered by the first query.  When the space is larger, one A* with
// LM-cut answers that state alone.  Deterministic; one object per thread.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "planner/heuristics/lm_cut.hpp"
#include "planner/heuristics/relaxed_exploration.hpp"
#include "planner/state.hpp"
#include "planner/task.hpp"

namespace explica::planner {

class ExactGoalDistance {
 public:
  ExactGoalDistance(const Task& task, Goal goal, std::size_t max_states = 200000);

  // Optimal plan cost from `s` to the goal; kInfiniteCost when the goal is unreachable, or when
  // the A* fallback exceeds its expansion limit.
  std::int64_t distance(const State& s);

  State project(const State& s) const;
  const std::vector<char>& relevant_facts() const { return relevant_; }

 private:
  bool enumerate_from(const State& projected);
  std::int64_t astar_from(const State& projected);

  const Task& task_;
  Goal goal_;
  std::size_t max_states_;
  std::vector<char> relevant_;
  std::vector<OperatorId> useful_ops_;
  State mask_;
  std::unordered_map<State, std::int64_t, StateHash> cache_;
  LmCut lm_cut_;
};

}  // namespace explica::planner
