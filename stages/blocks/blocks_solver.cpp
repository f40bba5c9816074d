#include "stages/blocks/blocks_solver.hpp"

#include <algorithm>
#include <queue>
#include <stdexcept>
#include <tuple>

namespace explica::stages::blocks {
namespace {

std::string geometry_key(const BlocksLayout& layout) {
  std::string key = "k" + std::to_string(layout.tower_height) + " n" + std::to_string(layout.block_count());
  for (const auto& stack : layout.stacks) {
    key += " [";
    for (int b : stack) key += std::to_string(b) + ",";
    key += "]";
  }
  return key;
}

// Search over (cost, length, insertion order): the order makes ties deterministic.
std::optional<BlocksPlan> best_first(const BlocksLayout& layout, bool weighted) {
  struct Node {
    BlocksState state;
    std::int64_t parent;
    BlocksAction action;
    std::int64_t cost, length;
  };
  std::vector<Node> nodes{{initial_state(layout), -1, {}, 0, 0}};
  std::unordered_map<std::uint64_t, std::int64_t> best;  // state key -> node of its best (cost, length)
  using Entry = std::tuple<std::int64_t, std::int64_t, std::int64_t>;  // cost, length, node
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  open.push({0, 0, 0});
  best[nodes[0].state.key()] = 0;
  while (!open.empty()) {
    const auto [cost, length, index] = open.top();
    open.pop();
    const Node node = nodes[static_cast<std::size_t>(index)];
    if (best[node.state.key()] != index) continue;  // superseded
    if (goal_reached(node.state)) {
      BlocksPlan plan;
      plan.cost = node.cost;
      for (std::int64_t n = index; nodes[static_cast<std::size_t>(n)].parent >= 0; n = nodes[static_cast<std::size_t>(n)].parent)
        plan.actions.push_back(action_text(layout, nodes[static_cast<std::size_t>(n)].action));
      std::reverse(plan.actions.begin(), plan.actions.end());
      return plan;
    }
    for (const auto& action : applicable_actions(layout, node.state)) {
      BlocksState next = apply(layout, node.state, action);
      const std::int64_t step_cost = action_cost(layout, action);
      const std::int64_t next_cost = cost + (weighted ? step_cost : 1), next_length = length + 1;
      const auto key = next.key();
      const auto it = best.find(key);
      if (it != best.end()) {
        const Node& known = nodes[static_cast<std::size_t>(it->second)];
        const std::int64_t known_cost = weighted ? known.cost : known.length;
        if (std::tie(known_cost, known.length) <= std::tie(next_cost, next_length)) continue;
      }
      nodes.push_back({std::move(next), index, action, node.cost + step_cost, next_length});
      const auto id = static_cast<std::int64_t>(nodes.size()) - 1;
      best[key] = id;
      open.push({next_cost, next_length, id});
    }
  }
  return std::nullopt;
}

}  // namespace

UniformCostDistances::UniformCostDistances(const BlocksLayout& layout) {
  // The component of undeclared states around the initial state.
  std::vector<BlocksState> states{initial_state(layout)};
  std::unordered_map<std::uint64_t, int> index{{states[0].key(), 0}};
  std::vector<std::vector<int>> neighbours;
  for (std::size_t head = 0; head < states.size(); ++head) {
    neighbours.emplace_back();
    const BlocksState s = states[head];
    for (const auto& action : applicable_actions(layout, s)) {
      if (action.kind == BlocksActionKind::declare_tower) continue;
      BlocksState next = apply(layout, s, action);
      const auto [it, inserted] = index.emplace(next.key(), static_cast<int>(states.size()));
      if (inserted) states.push_back(std::move(next));
      neighbours[head].push_back(it->second);
    }
  }
  std::vector<int> distance(states.size(), -1), queue;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i].tower_of(layout.tower_height)) {
      distance[i] = 1;  // declare-tower
      queue.push_back(static_cast<int>(i));
    }
  for (std::size_t head = 0; head < queue.size(); ++head)
    for (int n : neighbours[static_cast<std::size_t>(queue[head])])
      if (distance[static_cast<std::size_t>(n)] < 0) {
        distance[static_cast<std::size_t>(n)] = distance[static_cast<std::size_t>(queue[head])] + 1;
        queue.push_back(n);
      }
  distance_.reserve(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) distance_.emplace(states[i].key(), distance[i]);
}

int UniformCostDistances::operator()(const BlocksState& state) const {
  if (state.tower_declared) return 0;
  const auto it = distance_.find(state.key());
  if (it == distance_.end()) throw std::out_of_range("blocks state not reachable from the initial state");
  return it->second;
}

const UniformCostDistances& BlocksDistanceCache::distances_for(const BlocksLayout& layout) {
  auto& slot = tables_[geometry_key(layout)];
  if (!slot) slot = std::make_unique<UniformCostDistances>(layout);
  return *slot;
}

std::optional<BlocksPlan> cost_optimal_plan(const BlocksLayout& layout) { return best_first(layout, true); }
std::optional<BlocksPlan> uniform_cost_optimal_plan(const BlocksLayout& layout) { return best_first(layout, false); }

}  // namespace explica::stages::blocks
