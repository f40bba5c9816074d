#include "planner/search/exact_goal_distance.hpp"

#include <algorithm>
#include <functional>
#include <queue>
#include <tuple>

namespace explica::planner {

ExactGoalDistance::ExactGoalDistance(const Task& task, Goal goal, std::size_t max_states)
    : task_(task), goal_(std::move(goal)), max_states_(max_states), relevant_(task.num_facts(), 0),
      mask_(task.num_facts()), lm_cut_(task) {
  // Backward relevance: goal facts, then preconditions of operators adding a relevant fact.
  // Facts that must be false (negative goals and preconditions) are relevant too, and operators
  // deleting them are useful.
  std::vector<FactId> queue;
  auto mark = [&](FactId f) {
    if (!relevant_[static_cast<std::size_t>(f)]) {
      relevant_[static_cast<std::size_t>(f)] = 1;
      queue.push_back(f);
    }
  };
  for (FactId f : goal_.facts) mark(f);
  for (FactId f : goal_.negated) mark(f);
  std::vector<char> useful(task.num_operators(), 0);
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t o = 0; o < task.num_operators(); ++o) {
      if (useful[o]) continue;
      const Operator& op = task.op(static_cast<OperatorId>(o));
      bool adds_relevant = false;
      for (FactId f : op.add) adds_relevant |= relevant_[static_cast<std::size_t>(f)] != 0;
      for (FactId f : op.del) adds_relevant |= relevant_[static_cast<std::size_t>(f)] != 0;
      if (!adds_relevant) continue;
      useful[o] = 1;
      changed = true;
      for (FactId f : op.pre) mark(f);
      for (FactId f : op.pre_neg) mark(f);
    }
  }
  for (std::size_t o = 0; o < task.num_operators(); ++o)
    if (useful[o]) useful_ops_.push_back(static_cast<OperatorId>(o));
  for (std::size_t f = 0; f < task.num_facts(); ++f)
    if (relevant_[f]) mask_.set(static_cast<FactId>(f));
}

State ExactGoalDistance::project(const State& s) const {
  State p = s;
  auto& words = p.words();
  for (std::size_t w = 0; w < words.size(); ++w) words[w] &= mask_.words()[w];
  return p;
}

std::int64_t ExactGoalDistance::distance(const State& s) {
  if (goal_.impossible) return kInfiniteCost;
  const State p = project(s);
  if (auto it = cache_.find(p); it != cache_.end()) return it->second;
  if (enumerate_from(p)) return cache_.at(p);
  const std::int64_t d = astar_from(p);
  cache_.emplace(p, d);
  return d;
}

bool ExactGoalDistance::enumerate_from(const State& projected) {
  std::vector<State> states{projected};
  std::unordered_map<State, std::int32_t, StateHash> index{{projected, 0}};
  std::vector<std::vector<std::pair<std::int32_t, std::int64_t>>> predecessors(1);  // (from, cost)
  for (std::size_t i = 0; i < states.size(); ++i) {
    for (OperatorId o : useful_ops_) {
      if (!task_.applicable(o, states[i])) continue;
      State next = project(task_.successor(o, states[i]));
      auto [it, inserted] = index.emplace(next, static_cast<std::int32_t>(states.size()));
      if (inserted) {
        if (states.size() >= max_states_) return false;
        states.push_back(std::move(next));
        predecessors.emplace_back();
      }
      predecessors[static_cast<std::size_t>(it->second)].emplace_back(static_cast<std::int32_t>(i),
                                                                       task_.op(o).cost);
    }
  }
  std::vector<std::int64_t> cost(states.size(), kInfiniteCost);
  using Entry = std::pair<std::int64_t, std::int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (task_.satisfies(states[i], goal_)) {
      cost[i] = 0;
      open.emplace(0, static_cast<std::int32_t>(i));
    }
  while (!open.empty()) {
    const auto [c, i] = open.top();
    open.pop();
    if (c > cost[static_cast<std::size_t>(i)]) continue;
    for (const auto& [from, op_cost] : predecessors[static_cast<std::size_t>(i)]) {
      const std::int64_t via = c + op_cost;
      if (via < cost[static_cast<std::size_t>(from)]) {
        cost[static_cast<std::size_t>(from)] = via;
        open.emplace(via, from);
      }
    }
  }
  for (std::size_t i = 0; i < states.size(); ++i) cache_.emplace(states[i], cost[i]);
  return true;
}

std::int64_t ExactGoalDistance::astar_from(const State& projected) {
  constexpr std::uint64_t kMaxExpansions = 200000;
  // (f, h, insertion order, state index): ties to lower h, then FIFO, as planner::astar.
  using Entry = std::tuple<std::int64_t, std::int64_t, std::uint64_t, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  std::vector<State> states{projected};
  std::vector<std::int64_t> g{0};
  std::unordered_map<State, std::size_t, StateHash> index{{projected, 0}};
  std::uint64_t order = 0;
  const std::int64_t h0 = lm_cut_.value(projected, &goal_);
  if (h0 >= kInfiniteCost) return kInfiniteCost;
  open.emplace(h0, h0, order++, 0);
  std::uint64_t expansions = 0;
  while (!open.empty()) {
    const auto [f, h, unused, i] = open.top();
    open.pop();
    if (f - h != g[i]) continue;  // stale entry
    if (task_.satisfies(states[i], goal_)) return g[i];
    if (++expansions > kMaxExpansions) return kInfiniteCost;
    for (OperatorId o : useful_ops_) {
      if (!task_.applicable(o, states[i])) continue;
      State next = project(task_.successor(o, states[i]));
      const std::int64_t next_g = g[i] + task_.op(o).cost;
      auto [it, inserted] = index.emplace(next, states.size());
      if (!inserted && g[it->second] <= next_g) continue;
      if (inserted) {
        states.push_back(std::move(next));
        g.push_back(next_g);
      } else {
        g[it->second] = next_g;
      }
      const std::size_t j = it->second;
      const std::int64_t hj = lm_cut_.value(states[j], &goal_);
      if (hj >= kInfiniteCost) continue;
      open.emplace(next_g + hj, hj, order++, j);
    }
  }
  return kInfiniteCost;
}

}  // namespace explica::planner
