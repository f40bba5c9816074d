#pragma once
// Exact solvers on the blocks abstraction.
//
// UniformCostDistances: h*(s) with every action costing 1 — the simulated human's view, who
// cannot tell heavy from light — for every state reachable from the initial one.  The moves
// are reversible (pick-up/put-down, unstack/stack), so one multi-source breadth-first search
// from the states that hold a tower gives all distances; declare-tower adds 1 (0 once declared).
// BlocksDistanceCache shares the table between problems that differ only in names or costs
// (name permutations, other weights).
//
// cost_optimal_plan: Dijkstra with the layout's costs, ties broken by fewer actions, then by
// the fixed action order of applicable_actions(): the robot's OPT plan.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "stages/blocks/blocks_world.hpp"

namespace explica::stages::blocks {

class UniformCostDistances {
 public:
  explicit UniformCostDistances(const BlocksLayout& layout);
  // Throws std::out_of_range for a state not reachable from the layout's initial state.
  int operator()(const BlocksState& state) const;
  std::size_t state_count() const { return distance_.size(); }

 private:
  std::unordered_map<std::uint64_t, int> distance_;  // undeclared states -> moves to a tower
};

class BlocksDistanceCache {
 public:
  const UniformCostDistances& distances_for(const BlocksLayout& layout);
  std::size_t layouts_cached() const { return tables_.size(); }

 private:
  std::map<std::string, std::unique_ptr<UniformCostDistances>> tables_;
};

struct BlocksPlan {
  std::vector<std::string> actions;
  std::int64_t cost = 0;
};

std::optional<BlocksPlan> cost_optimal_plan(const BlocksLayout& layout);
// A shortest plan ignoring weights (ties by the fixed action order); its cost uses the weights.
std::optional<BlocksPlan> uniform_cost_optimal_plan(const BlocksLayout& layout);

}  // namespace explica::stages::blocks
