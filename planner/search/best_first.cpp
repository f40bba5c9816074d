// Eager best-first searches: GBFS (optionally with a preferred-operator open list) and A*.
#include <algorithm>
#include <functional>
#include <queue>

#include "planner/search/search.hpp"
#include "planner/search/search_limits_guard.hpp"
#include "planner/state_registry.hpp"
#include "planner/successor_generator.hpp"

namespace explica::planner {

const char* to_string(SearchStatus s) {
  switch (s) {
    case SearchStatus::solved: return "solved";
    case SearchStatus::unsolvable: return "unsolvable";
    case SearchStatus::limit: return "limit";
  }
  return "?";
}

namespace {

struct Node {
  StateId parent = kNoState;
  OperatorId via = kNoOperator;
  std::int64_t g = 0;
  std::int64_t h = 0;
  std::uint32_t depth = 0;
  bool closed = false;
  bool dead = false;
  std::uint32_t preferred_begin = 0, preferred_end = 0;  // into the preferred pool
  std::shared_ptr<const NodeData> data;
};

// Nodes indexed by StateId, plus path reconstruction for evaluators.
class NodeTable final : public PathSource {
 public:
  std::vector<Node> nodes;
  void append_path(std::int64_t node, std::vector<OperatorId>& out) const override {
    std::size_t first = out.size();
    for (auto n = static_cast<StateId>(node); n != kNoState && nodes[static_cast<std::size_t>(n)].via != kNoOperator;
         n = nodes[static_cast<std::size_t>(n)].parent)
      out.push_back(nodes[static_cast<std::size_t>(n)].via);
    std::reverse(out.begin() + static_cast<long>(first), out.end());
  }
  std::size_t bytes() const { return nodes.capacity() * sizeof(Node); }
};

void finish(SearchResult& r, const Task& task, const NodeTable& table, StateId goal, detail::LimitGuard& guard) {
  r.status = SearchStatus::solved;
  table.append_path(goal, r.plan);
  r.cost = 0;
  for (OperatorId o : r.plan) r.cost += task.op(o).cost;
  r.counters = guard.counters;
  r.counters.wall_seconds = guard.elapsed();
}

struct OpenEntry {
  std::int64_t key1, key2;
  std::uint64_t seq;
  StateId id;
  std::int64_t g;
  bool operator>(const OpenEntry& o) const {
    if (key1 != o.key1) return key1 > o.key1;
    if (key2 != o.key2) return key2 > o.key2;
    return seq > o.seq;
  }
};
using OpenList = std::priority_queue<OpenEntry, std::vector<OpenEntry>, std::greater<>>;

}  // namespace

namespace detail {

SearchResult greedy_best_first(const Task& task, Evaluator& evaluator, const GbfsOptions& options, LimitGuard& guard) {
  SearchResult result;
  StateRegistry registry(task.num_facts());
  SuccessorGenerator successors(task);
  NodeTable table;
  std::vector<OperatorId> preferred_pool, applicable;
  std::vector<char> is_preferred(task.num_operators(), 0);
  const bool use_preferred = options.use_preferred && evaluator.provides_preferred();
  OpenList open_all, open_preferred;
  std::int64_t priority_all = 0, priority_preferred = 0;
  std::uint64_t seq = 0;
  Evaluation eval;
  State state = task.initial_state(), next;

  auto evaluate_into = [&](StateId id, const State& s, StateId parent, OperatorId via) {
    eval.clear();
    const Node* p = parent == kNoState ? nullptr : &table.nodes[static_cast<std::size_t>(parent)];
    EvaluationContext ctx{task, s, via, p ? p->data.get() : nullptr, p ? p->g + task.op(via).cost : 0,
                          p ? p->depth + 1u : 0u, &table, parent};
    evaluator.evaluate(ctx, eval);
    ++guard.counters.evaluations;
    Node& n = table.nodes[static_cast<std::size_t>(id)];
    n.parent = parent;
    n.via = via;
    n.g = ctx.g;
    n.depth = static_cast<std::uint32_t>(ctx.depth);
    n.h = eval.value;
    n.dead = eval.value >= kInfiniteCost;
    n.data = std::move(eval.data);
    n.preferred_begin = static_cast<std::uint32_t>(preferred_pool.size());
    if (use_preferred && !n.dead) preferred_pool.insert(preferred_pool.end(), eval.preferred.begin(), eval.preferred.end());
    n.preferred_end = static_cast<std::uint32_t>(preferred_pool.size());
  };

  bool inserted = false;
  StateId root = registry.insert(state, inserted);
  table.nodes.emplace_back();
  evaluate_into(root, state, kNoState, kNoOperator);
  result.initial_h = table.nodes[0].h;
  if (table.nodes[0].dead) {
    result.status = SearchStatus::unsolvable;
    result.counters = guard.counters;
    result.counters.wall_seconds = guard.elapsed();
    return result;
  }
  if (task.is_goal(state)) {
    finish(result, task, table, root, guard);
    return result;
  }
  std::int64_t best_h = table.nodes[0].h;
  open_all.push({best_h, 0, seq++, root, 0});

  for (;;) {
    OpenList* list = nullptr;
    if (use_preferred && !open_preferred.empty() && (open_all.empty() || priority_preferred <= priority_all)) {
      list = &open_preferred;
      ++priority_preferred;
    } else if (!open_all.empty()) {
      list = &open_all;
      ++priority_all;
    } else if (use_preferred && !open_preferred.empty()) {
      list = &open_preferred;
    } else {
      result.status = SearchStatus::unsolvable;
      break;
    }
    OpenEntry top = list->top();
    list->pop();
    Node& node = table.nodes[static_cast<std::size_t>(top.id)];
    if (node.closed) continue;
    if (auto why = guard.exceeded(registry.memory_bytes() + table.bytes() + preferred_pool.capacity() * 4 +
                                  (open_all.size() + open_preferred.size()) * sizeof(OpenEntry))) {
      result.status = SearchStatus::limit;
      result.limit_reached = *why;
      break;
    }
    node.closed = true;
    ++guard.counters.expansions;
    registry.get(top.id, state);
    successors.applicable(state, applicable);
    const std::uint32_t pb = node.preferred_begin, pe = node.preferred_end;
    for (std::uint32_t k = pb; k < pe; ++k) is_preferred[static_cast<std::size_t>(preferred_pool[k])] = 1;
    StateId parent = top.id;
    bool solved = false;
    for (OperatorId o : applicable) {
      next = state;
      task.apply_in_place(o, next);
      ++guard.counters.generated;
      StateId id = registry.insert(next, inserted);
      if (!inserted) continue;
      table.nodes.emplace_back();
      evaluate_into(id, next, parent, o);
      Node& child = table.nodes[static_cast<std::size_t>(id)];
      if (child.dead) continue;
      if (task.is_goal(next)) {
        finish(result, task, table, id, guard);
        solved = true;
        break;
      }
      open_all.push({child.h, 0, seq, id, child.g});
      if (use_preferred && is_preferred[static_cast<std::size_t>(o)]) open_preferred.push({child.h, 0, seq, id, child.g});
      ++seq;
      if (child.h < best_h) {
        best_h = child.h;
        priority_preferred -= options.preferred_boost;
      }
    }
    for (std::uint32_t k = pb; k < pe; ++k) is_preferred[static_cast<std::size_t>(preferred_pool[k])] = 0;
    if (solved) return result;
  }
  result.counters = guard.counters;
  result.counters.wall_seconds = guard.elapsed();
  return result;
}

}  // namespace detail

SearchResult greedy_best_first(const Task& task, Evaluator& evaluator, const GbfsOptions& options) {
  detail::LimitGuard guard(options.limits);
  return detail::greedy_best_first(task, evaluator, options, guard);
}

SearchResult astar(const Task& task, Evaluator& evaluator, const AstarOptions& options) {
  detail::LimitGuard guard(options.limits);
  SearchResult result;
  StateRegistry registry(task.num_facts());
  SuccessorGenerator successors(task);
  NodeTable table;
  std::vector<OperatorId> applicable;
  OpenList open;
  std::uint64_t seq = 0;
  Evaluation eval;
  State state = task.initial_state(), next;

  auto evaluate = [&](const State& s, StateId parent, OperatorId via, std::int64_t g, std::uint32_t depth) {
    eval.clear();
    const Node* p = parent == kNoState ? nullptr : &table.nodes[static_cast<std::size_t>(parent)];
    EvaluationContext ctx{task, s, via, p ? p->data.get() : nullptr, g, depth, &table, parent};
    evaluator.evaluate(ctx, eval);
    ++guard.counters.evaluations;
  };

  bool inserted = false;
  StateId root = registry.insert(state, inserted);
  table.nodes.emplace_back();
  evaluate(state, kNoState, kNoOperator, 0, 0);
  table.nodes[0].h = eval.value;
  table.nodes[0].data = std::move(eval.data);
  result.initial_h = eval.value;
  if (eval.value >= kInfiniteCost) {
    result.status = SearchStatus::unsolvable;
    result.counters = guard.counters;
    result.counters.wall_seconds = guard.elapsed();
    return result;
  }
  open.push({table.nodes[0].h, table.nodes[0].h, seq++, root, 0});
  while (!open.empty()) {
    OpenEntry top = open.top();
    open.pop();
    Node& node = table.nodes[static_cast<std::size_t>(top.id)];
    if (node.closed || top.g != node.g) continue;  // stale entry
    registry.get(top.id, state);
    if (task.is_goal(state)) {
      finish(result, task, table, top.id, guard);
      return result;
    }
    if (auto why = guard.exceeded(registry.memory_bytes() + table.bytes() + open.size() * sizeof(OpenEntry))) {
      result.status = SearchStatus::limit;
      result.limit_reached = *why;
      result.counters = guard.counters;
      result.counters.wall_seconds = guard.elapsed();
      return result;
    }
    node.closed = true;
    ++guard.counters.expansions;
    const std::int64_t g = node.g;
    const std::uint32_t depth = node.depth;
    const StateId parent = top.id;
    successors.applicable(state, applicable);
    for (OperatorId o : applicable) {
      next = state;
      task.apply_in_place(o, next);
      ++guard.counters.generated;
      const std::int64_t child_g = g + task.op(o).cost;
      StateId id = registry.insert(next, inserted);
      if (inserted) {
        table.nodes.emplace_back();
        evaluate(next, parent, o, child_g, depth + 1);
        Node& child = table.nodes[static_cast<std::size_t>(id)];
        child.h = eval.value;
        child.data = std::move(eval.data);
        child.dead = eval.value >= kInfiniteCost;
      } else {
        Node& child = table.nodes[static_cast<std::size_t>(id)];
        if (child.dead || child_g >= child.g) continue;
        child.closed = false;  // reopen: the heuristic need not be consistent
      }
      Node& child = table.nodes[static_cast<std::size_t>(id)];
      if (child.dead) continue;
      child.parent = parent;
      child.via = o;
      child.g = child_g;
      child.depth = depth + 1;
      open.push({child_g + child.h, child.h, seq++, id, child_g});
    }
  }
  result.status = SearchStatus::unsolvable;
  result.counters = guard.counters;
  result.counters.wall_seconds = guard.elapsed();
  return result;
}

}  // namespace explica::planner
