// Eager best-first searches: GBFS (optionally with a preferred-operator open list) and A*.
// A* keeps its memory small (issue 17): states packed by at-most-one groups in the registry,
// 16 bytes of search information per state in fixed chunks, and a bucket open list of 4-byte ids.
#include <algorithm>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <type_traits>

#include "planner/search/astar_memory.hpp"
#include "planner/relevance.hpp"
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

// A solved search's result: the path to `goal` in `table` (GBFS's nodes or A*'s), its cost and counters.
void finish(SearchResult& r, const Task& task, const PathSource& table, StateId goal, detail::LimitGuard& guard) {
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

namespace {

// Grows in fixed chunks: no element is ever copied and no doubling spike counts towards peak memory.
template <class T>
class ChunkedVector {
 public:
  T& operator[](std::size_t i) { return chunks_[i >> kShift][i & kMask]; }
  const T& operator[](std::size_t i) const { return chunks_[i >> kShift][i & kMask]; }
  T& emplace_back() {
    if ((size_ >> kShift) == chunks_.size()) chunks_.push_back(std::make_unique<T[]>(kMask + 1));
    return (*this)[size_++];
  }
  std::size_t size() const { return size_; }
  std::size_t bytes() const { return chunks_.size() * (kMask + 1) * sizeof(T) + chunks_.capacity() * sizeof(void*); }

 private:
  static constexpr std::size_t kShift = 14, kMask = (std::size_t{1} << kShift) - 1;
  std::vector<std::unique_ptr<T[]>> chunks_;
  std::size_t size_ = 0;
};

// A*'s per-state search information, indexed by StateId: 8 bytes with 16-bit costs, 12 with
// 32-bit ones (Fast Downward keeps 16 in SearchNodeInfo, plus its heuristic cache; issue 32 item
// 3).  h is the evaluation at insertion (never recomputed on reopening); the two flags take h's
// top bits, so 16-bit h values stay below 2^14 and 32-bit ones below 2^30 (a larger one reruns
// the search with wider costs).  Not kept:
// the depth of a path (EvaluationContext::depth), counted along the parents once per expansion,
// a few dozen steps against LM-cut's work per child; and the operator that reached the state,
// found again when a path is read (AstarNodes::via): the first operator in successor order
// leading from the parent to the state at the cost g(state) - g(parent), which is the one the
// search recorded (a later one of the same cost never replaces it), so plans are unchanged.
template <class Cost>
struct AstarNode {
  using Bits = std::make_unsigned_t<Cost>;
  static constexpr int kFlagShift = static_cast<int>(sizeof(Cost) * 8) - 2;
  static constexpr std::int64_t kMaxH = (std::int64_t{1} << kFlagShift) - 1;
  StateId parent = kNoState;  // kNoState at the root
  Cost g = 0;
  Bits h_and_flags = 0;

  std::int64_t h() const { return static_cast<std::int64_t>(h_and_flags & static_cast<Bits>(kMaxH)); }
  void set_h(std::int64_t h) { h_and_flags = (h_and_flags & ~static_cast<Bits>(kMaxH)) | static_cast<Bits>(h); }
  bool closed() const { return (h_and_flags >> kFlagShift) & 1u; }
  bool dead() const { return (h_and_flags >> (kFlagShift + 1)) & 1u; }
  void set_closed(bool on) { set_bit(kFlagShift, on); }
  void set_dead(bool on) { set_bit(kFlagShift + 1, on); }

 private:
  void set_bit(int bit, bool on) {
    const Bits mask = static_cast<Bits>(Bits{1} << bit);
    h_and_flags = on ? (h_and_flags | mask) : (h_and_flags & static_cast<Bits>(~mask));
  }
};

template <class Cost>
class AstarNodes final : public PathSource {
 public:
  AstarNodes(const Task& task, const StateRegistry& registry, const SuccessorGenerator& successors,
             const Relevance* relevance)
      : task_(task), registry_(registry), successors_(successors), relevance_(relevance) {}
  ChunkedVector<AstarNode<Cost>> nodes;
  // Evaluator data by StateId, only as far as the last state that got any (most evaluators keep none).
  std::vector<std::shared_ptr<const NodeData>> data;

  AstarNode<Cost>& operator[](StateId id) { return nodes[static_cast<std::size_t>(id)]; }
  const NodeData* data_of(StateId id) const {
    return static_cast<std::size_t>(id) < data.size() ? data[static_cast<std::size_t>(id)].get() : nullptr;
  }
  void set_data(StateId id, std::shared_ptr<const NodeData> d) {
    if (!d) return;
    if (static_cast<std::size_t>(id) >= data.size()) data.resize(static_cast<std::size_t>(id) + 1);
    data[static_cast<std::size_t>(id)] = std::move(d);
  }
  void append_path(std::int64_t node, std::vector<OperatorId>& out) const override {
    std::size_t first = out.size();
    for (auto n = static_cast<StateId>(node); nodes[static_cast<std::size_t>(n)].parent != kNoState;
         n = nodes[static_cast<std::size_t>(n)].parent)
      out.push_back(via(n));
    std::reverse(out.begin() + static_cast<long>(first), out.end());
  }
  std::uint32_t depth(StateId id) const {
    std::uint32_t d = 0;
    for (auto n = id; nodes[static_cast<std::size_t>(n)].parent != kNoState; n = nodes[static_cast<std::size_t>(n)].parent) ++d;
    return d;
  }
  // The operator that reached `id` from its parent (see AstarNode).
  OperatorId via(StateId id) const {
    const AstarNode<Cost>& n = nodes[static_cast<std::size_t>(id)];
    const std::int64_t cost = static_cast<std::int64_t>(n.g) - nodes[static_cast<std::size_t>(n.parent)].g;
    registry_.get(n.parent, before_);
    registry_.get(id, after_);
    successors_.applicable(before_, ops_);
    for (OperatorId o : ops_) {
      if (task_.op(o).cost != cost) continue;
      if (relevance_ && !relevance_->keeps(o)) continue;
      next_ = before_;
      task_.apply_in_place(o, next_);
      if (relevance_) relevance_->project(next_);
      if (next_ == after_) return o;
    }
    return kNoOperator;  // unreachable: the search reached `id` from its parent
  }
  std::size_t bytes() const { return nodes.bytes() + data.capacity() * sizeof(data[0]); }

 private:
  const Task& task_;
  const StateRegistry& registry_;
  const SuccessorGenerator& successors_;
  const Relevance* relevance_;  // null: the whole task is searched
  mutable State before_, after_, next_;
  mutable std::vector<OperatorId> ops_;
};

// A*'s open list: one FIFO of state ids per (f, h) bucket, buckets in ascending (f, h).  Popping
// the first id of the first bucket is exactly the order (f, h, insertion) of a priority queue of
// (f, h, seq) entries, at 4 bytes an entry instead of 40.  An entry is stale when its state was
// closed or reached more cheaply since: g = f - h no longer matches the node's g.
class BucketOpenList {
 public:
  void push(std::int64_t f, std::int64_t h, StateId id) {
    if (last_ == buckets_.end() || last_->first != std::pair{f, h}) last_ = buckets_.try_emplace({f, h}).first;
    last_->second.push_back(id);
    ++size_;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  // Removes the first entry; returns its id, f and h.
  StateId pop(std::int64_t& f, std::int64_t& h) {
    auto it = buckets_.begin();
    f = it->first.first;
    h = it->first.second;
    StateId id = it->second.front();
    it->second.pop_front();
    --size_;
    if (it->second.empty()) {
      if (last_ == it) last_ = buckets_.end();
      buckets_.erase(it);
    }
    return id;
  }
  // Entries plus a deque's fixed cost (node map and one 512-byte block) per bucket.
  std::size_t bytes() const { return size_ * sizeof(StateId) + buckets_.size() * 640; }

 private:
  std::map<std::pair<std::int64_t, std::int64_t>, std::deque<StateId>> buckets_;
  std::map<std::pair<std::int64_t, std::int64_t>, std::deque<StateId>>::iterator last_ = buckets_.end();
  std::size_t size_ = 0;
};

void record_memory(AstarMemory& m, const StateRegistry& registry, std::size_t search_bytes) {
  m.states = registry.size();
  m.registry_bytes = registry.memory_bytes();
  m.search_bytes = search_bytes;
}

// A* with costs of type Cost; returns false (and leaves `result` alone) when a g or h value does
// not fit Cost, so that the caller reruns with 64-bit costs.
template <class Cost>
bool astar_with(const Task& task, Evaluator& evaluator, const Relevance* prune, detail::LimitGuard& guard,
                SearchResult& result, AstarMemory& memory) {
  constexpr std::int64_t kMaxCost = std::numeric_limits<Cost>::max();
  constexpr std::int64_t kMaxH = AstarNode<Cost>::kMaxH;
  auto registry = StateRegistry(std::make_shared<const StatePacker>(task));
  SuccessorGenerator successors(task);
  AstarNodes<Cost> table(task, registry, successors, prune);
  std::vector<OperatorId> applicable;
  BucketOpenList open;
  Evaluation eval;
  State state = task.initial_state(), next;
  if (prune) prune->project(state);
  auto bytes = [&] { return registry.memory_bytes() + table.bytes() + open.bytes(); };
  auto done = [&](SearchStatus status) {
    result.status = status;
    result.counters = guard.counters;
    result.counters.wall_seconds = guard.elapsed();
    record_memory(memory, registry, bytes());
    return true;
  };

  auto evaluate = [&](const State& s, StateId parent, OperatorId via, std::int64_t g, std::uint32_t depth) {
    eval.clear();
    EvaluationContext ctx{task, s, via, parent == kNoState ? nullptr : table.data_of(parent), g, depth, &table, parent};
    evaluator.evaluate(ctx, eval);
    ++guard.counters.evaluations;
  };

  bool inserted = false;
  StateId root = registry.insert(state, inserted);
  table.nodes.emplace_back();
  evaluate(state, kNoState, kNoOperator, 0, 0);
  result.initial_h = eval.value;
  if (eval.value >= kInfiniteCost) return done(SearchStatus::unsolvable);
  if (eval.value > kMaxH) return false;
  table[root].set_h(eval.value);
  table.set_data(root, std::move(eval.data));
  open.push(eval.value, eval.value, root);
  while (!open.empty()) {
    std::int64_t f = 0, h = 0;
    const StateId id = open.pop(f, h);
    AstarNode<Cost>& node = table[id];
    if (node.closed() || f - h != node.g) continue;  // stale entry
    registry.get(id, state);
    if (task.is_goal(state)) {
      finish(result, task, table, id, guard);
      record_memory(memory, registry, bytes());
      return true;
    }
    if (auto why = guard.exceeded(bytes())) {
      result.limit_reached = *why;
      return done(SearchStatus::limit);
    }
    node.set_closed(true);
    ++guard.counters.expansions;
    const std::int64_t g = node.g;
    const std::uint32_t depth = table.depth(id);
    successors.applicable(state, applicable);
    for (OperatorId o : applicable) {
      if (prune && !prune->keeps(o)) continue;
      next = state;
      task.apply_in_place(o, next);
      if (prune) prune->project(next);
      ++guard.counters.generated;
      const std::int64_t child_g = g + task.op(o).cost;
      if (child_g > kMaxCost) return false;
      const StateId child_id = registry.insert(next, inserted);
      if (inserted) {
        table.nodes.emplace_back();
        evaluate(next, id, o, child_g, depth + 1);
        AstarNode<Cost>& child = table[child_id];
        child.set_dead(eval.value >= kInfiniteCost);
        if (!child.dead() && eval.value > kMaxH) return false;
        child.set_h(child.dead() ? 0 : eval.value);
        table.set_data(child_id, std::move(eval.data));
      } else {
        AstarNode<Cost>& child = table[child_id];
        if (child.dead() || child_g >= child.g) continue;
        child.set_closed(false);  // reopen: the heuristic need not be consistent
      }
      AstarNode<Cost>& child = table[child_id];
      if (child.dead()) continue;
      child.parent = id;
      child.g = static_cast<Cost>(child_g);
      open.push(child_g + child.h(), child.h(), child_id);
    }
  }
  return done(SearchStatus::unsolvable);
}

}  // namespace

SearchResult astar(const Task& task, Evaluator& evaluator, const AstarOptions& options, AstarMemory& memory) {
  detail::LimitGuard guard(options.limits);
  // The relevant part of the task (relevance.hpp), when anything is irrelevant: the search is the
  // projection's, the same optimal cost with fewer states.  Once for every attempt below.
  const Relevance relevant = relevance(task);
  const Relevance* prune = relevant.prunes_nothing() ? nullptr : &relevant;
  // 16-bit g and h first (8-byte nodes; IPC tasks' costs fit), then 32, then 64: a g or h that
  // does not fit reruns the same search with wider costs (same expansions, same plan).
  SearchResult result;
  auto attempt = [&](auto run) {
    guard.counters = {};
    result = {};
    return run(task, evaluator, prune, guard, result, memory);
  };
  if (!attempt(astar_with<std::int16_t>) && !attempt(astar_with<std::int32_t>)) attempt(astar_with<std::int64_t>);
  return result;
}

SearchResult astar(const Task& task, Evaluator& evaluator, const AstarOptions& options) {
  AstarMemory memory;
  return astar(task, evaluator, options, memory);
}

}  // namespace explica::planner
