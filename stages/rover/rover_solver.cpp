#include "stages/rover/rover_solver.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace explica::stages::rover {
namespace {

// Every successor of `state`, in the fixed order documented in the header.
template <class Visit>
void for_each_successor(const RoverLayout& layout, const RoverState& state, Visit&& visit) {
  for (int to : layout.neighbours(state.position)) {
    const RoverAction action{RoverActionKind::navigate, state.position, to};
    visit(action, apply(layout, state, action));
  }
  for (RoverActionKind kind : {RoverActionKind::load, RoverActionKind::unload, RoverActionKind::observe}) {
    const RoverAction action{kind, state.position, state.position};
    if (inapplicability(layout, state, action).empty()) visit(action, apply(layout, state, action));
  }
}

}  // namespace

PublicGoalDistances::PublicGoalDistances(const RoverLayout& layout)
    : resource_bits_(static_cast<int>(layout.resources.size())),
      storage_bits_(static_cast<int>(layout.storage.size())),
      observation_bits_(static_cast<int>(layout.observations.size())) {
  const int mask_bits = 1 + resource_bits_ + storage_bits_ + observation_bits_;
  if (mask_bits > 20 || static_cast<std::uint64_t>(layout.cell_count()) << mask_bits > kMaxAbstractStates)
    throw std::invalid_argument("rover layout too large for the exact solver (" + layout.public_key() + ")");
  const std::size_t n = static_cast<std::size_t>(layout.cell_count()) << mask_bits;
  RoverLayout public_layout = layout;
  public_layout.hidden.clear();

  // Forward edges once, then breadth-first search on the reversed graph from every goal state.
  auto state_at = [&](std::size_t index) {
    RoverState s;
    s.observed = static_cast<std::uint32_t>(index & ((1u << observation_bits_) - 1));
    index >>= observation_bits_;
    s.stored = static_cast<std::uint32_t>(index & ((1u << storage_bits_) - 1));
    index >>= storage_bits_;
    s.resources_left = static_cast<std::uint32_t>(index & ((1u << resource_bits_) - 1));
    index >>= resource_bits_;
    s.loaded = index & 1u;
    s.position = static_cast<int>(index >> 1);
    return s;
  };
  std::vector<std::uint32_t> predecessor_count(n + 1, 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;  // (to, from)
  edges.reserve(n * 5);
  for (std::size_t from = 0; from < n; ++from) {
    for_each_successor(public_layout, state_at(from), [&](const RoverAction&, const RoverState& next) {
      edges.emplace_back(static_cast<std::uint32_t>(index_of(next)), static_cast<std::uint32_t>(from));
    });
  }
  for (const auto& [to, from] : edges) ++predecessor_count[to + 1];
  for (std::size_t i = 0; i < n; ++i) predecessor_count[i + 1] += predecessor_count[i];
  std::vector<std::uint32_t> predecessors(edges.size());
  std::vector<std::uint32_t> fill(predecessor_count.begin(), predecessor_count.end() - 1);
  for (const auto& [to, from] : edges) predecessors[fill[to]++] = from;

  distance_.assign(n, static_cast<std::int16_t>(kUnreachable));
  std::vector<std::uint32_t> queue;
  queue.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (public_goal_reached(public_layout, state_at(i))) {
      distance_[i] = 0;
      queue.push_back(static_cast<std::uint32_t>(i));
    }
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t s = queue[head];
    for (std::uint32_t e = predecessor_count[s]; e < predecessor_count[s + 1]; ++e) {
      const std::uint32_t p = predecessors[e];
      if (distance_[p] != kUnreachable) continue;
      distance_[p] = static_cast<std::int16_t>(distance_[s] + 1);
      queue.push_back(p);
    }
  }
}

std::size_t PublicGoalDistances::index_of(const RoverState& s) const {
  std::size_t index = static_cast<std::size_t>(s.position) * 2 + (s.loaded ? 1 : 0);
  index = (index << resource_bits_) | s.resources_left;
  index = (index << storage_bits_) | s.stored;
  index = (index << observation_bits_) | s.observed;
  return index;
}

int PublicGoalDistances::operator()(const RoverState& state) const { return distance_.at(index_of(state)); }

const PublicGoalDistances& RoverDistanceCache::distances_for(const RoverLayout& layout) {
  auto& slot = tables_[layout.public_key()];
  if (slot) {
    ++hits_;
  } else {
    ++misses_;
    slot = std::make_unique<PublicGoalDistances>(layout);
  }
  return *slot;
}

std::optional<std::vector<std::string>> optimal_plan(const RoverLayout& layout, RoverGoal goal) {
  RoverLayout searched = layout;
  if (goal == RoverGoal::public_goal) searched.hidden.clear();
  auto reached = [&](const RoverState& s) { return full_goal_reached(searched, s); };
  auto key = [](const RoverState& s) {
    return (static_cast<std::uint64_t>(s.position) << 48) | (static_cast<std::uint64_t>(s.loaded) << 47) |
           (static_cast<std::uint64_t>(s.resources_left) << 36) | (static_cast<std::uint64_t>(s.stored) << 24) |
           (static_cast<std::uint64_t>(s.observed) << 12) | s.visited_hidden;
  };
  if (searched.resources.size() > 11 || searched.storage.size() > 12 || searched.observations.size() > 12 ||
      searched.hidden.size() > 12)
    throw std::invalid_argument("rover layout too large for the exact solver");
  struct Node {
    RoverState state;
    std::int64_t parent;
    RoverAction action;
  };
  std::vector<Node> nodes{{initial_state(searched), -1, {}}};
  std::unordered_map<std::uint64_t, std::int64_t> seen{{key(nodes[0].state), 0}};
  std::int64_t goal_node = reached(nodes[0].state) ? 0 : -1;
  for (std::size_t head = 0; head < nodes.size() && goal_node < 0; ++head) {
    const RoverState state = nodes[head].state;
    for_each_successor(searched, state, [&](const RoverAction& action, const RoverState& next) {
      if (goal_node >= 0 || !seen.emplace(key(next), static_cast<std::int64_t>(nodes.size())).second) return;
      nodes.push_back({next, static_cast<std::int64_t>(head), action});
      if (reached(next)) goal_node = static_cast<std::int64_t>(nodes.size()) - 1;
    });
  }
  if (goal_node < 0) return std::nullopt;
  std::vector<std::string> plan;
  for (std::int64_t n = goal_node; nodes[n].parent >= 0; n = nodes[n].parent)
    plan.push_back(action_text(searched, nodes[n].action));
  std::reverse(plan.begin(), plan.end());
  return plan;
}

}  // namespace explica::stages::rover
