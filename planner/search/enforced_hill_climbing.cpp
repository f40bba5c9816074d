// FF's enforced hill climbing: from the current state, breadth-first search (over helpful actions)
// until a state with a strictly better value (or a goal) is found; commit to it and repeat.
#include <algorithm>

#include "planner/search/search.hpp"
#include "planner/search/search_limits_guard.hpp"
#include "planner/state_registry.hpp"
#include "planner/successor_generator.hpp"

namespace explica::planner {

namespace {

struct PlateauNode {
  StateId state = kNoState;
  std::int64_t parent = -1;
  OperatorId via = kNoOperator;
  std::int64_t g = 0;
  std::size_t depth = 0;
  std::int64_t h = 0;
  std::uint32_t preferred_begin = 0, preferred_end = 0;
  std::shared_ptr<const NodeData> data;
};

// The committed path followed by the current breadth-first tree.
class PlateauPaths final : public PathSource {
 public:
  std::vector<OperatorId> committed;
  std::vector<PlateauNode> nodes;
  void append_path(std::int64_t node, std::vector<OperatorId>& out) const override {
    out.insert(out.end(), committed.begin(), committed.end());
    std::size_t first = out.size();
    for (auto n = node; n > 0; n = nodes[static_cast<std::size_t>(n)].parent) out.push_back(nodes[static_cast<std::size_t>(n)].via);
    std::reverse(out.begin() + static_cast<long>(first), out.end());
  }
};

}  // namespace

SearchResult enforced_hill_climbing(const Task& task, Evaluator& evaluator, const EhcOptions& options) {
  detail::LimitGuard guard(options.limits);
  SearchResult result;
  SuccessorGenerator successors(task);
  StateRegistry seen(task.num_facts());
  PlateauPaths paths;
  std::vector<OperatorId> pool, applicable;
  Evaluation eval;
  const bool helpful_only = options.helpful_actions_only && evaluator.provides_preferred();

  auto done = [&](SearchStatus status) {
    result.status = status;
    result.counters = guard.counters;
    result.counters.wall_seconds = guard.elapsed();
    return result;
  };

  State current = task.initial_state(), state, next;
  EvaluationContext root_ctx{task, current, kNoOperator, nullptr, 0, 0, &paths, -1};
  evaluator.evaluate(root_ctx, eval);
  ++guard.counters.evaluations;
  result.initial_h = eval.value;
  if (eval.value >= kInfiniteCost) return done(SearchStatus::unsolvable);  // relaxed dead end: truly unsolvable
  PlateauNode current_node{kNoState, -1, kNoOperator, 0, 0, eval.value, 0, 0, std::move(eval.data)};
  std::vector<OperatorId> current_preferred = eval.preferred;
  std::int64_t current_g = 0;

  while (!task.is_goal(current)) {
    // One breadth-first search from `current` (FF forgets states between iterations).
    seen = StateRegistry(task.num_facts());
    paths.nodes.clear();
    pool.assign(current_preferred.begin(), current_preferred.end());
    bool inserted = false;
    current_node.state = seen.insert(current, inserted);
    current_node.preferred_begin = 0;
    current_node.preferred_end = static_cast<std::uint32_t>(pool.size());
    current_node.g = current_g;
    current_node.depth = paths.committed.size();
    paths.nodes.push_back(current_node);
    std::int64_t found = -1;
    const std::uint64_t evaluations_before = guard.counters.evaluations;
    bool plateau_too_large = false;
    for (std::size_t i = 0; i < paths.nodes.size() && found < 0 && !plateau_too_large; ++i) {
      if (options.max_plateau_evaluations && guard.counters.evaluations - evaluations_before >= options.max_plateau_evaluations) {
        plateau_too_large = true;
        break;
      }
      if (auto why = guard.exceeded(seen.memory_bytes() + paths.nodes.capacity() * sizeof(PlateauNode) + pool.capacity() * 4)) {
        result.limit_reached = *why;
        return done(SearchStatus::limit);
      }
      ++guard.counters.expansions;
      seen.get(paths.nodes[i].state, state);
      if (helpful_only) {
        applicable.assign(pool.begin() + paths.nodes[i].preferred_begin, pool.begin() + paths.nodes[i].preferred_end);
      } else {
        successors.applicable(state, applicable);
      }
      for (OperatorId o : applicable) {
        if (!task.applicable(o, state)) continue;  // a careless evaluator's preferred operator
        next = state;
        task.apply_in_place(o, next);
        ++guard.counters.generated;
        StateId id = seen.insert(next, inserted);
        if (!inserted) continue;
        const PlateauNode& parent = paths.nodes[i];
        eval.clear();
        EvaluationContext ctx{task, next, o, parent.data.get(), parent.g + task.op(o).cost, parent.depth + 1, &paths,
                              static_cast<std::int64_t>(i)};
        evaluator.evaluate(ctx, eval);
        ++guard.counters.evaluations;
        if (eval.value >= kInfiniteCost) continue;
        PlateauNode child{id, static_cast<std::int64_t>(i), o, ctx.g, ctx.depth, eval.value,
                          static_cast<std::uint32_t>(pool.size()), 0, std::move(eval.data)};
        pool.insert(pool.end(), eval.preferred.begin(), eval.preferred.end());
        child.preferred_end = static_cast<std::uint32_t>(pool.size());
        const bool better = eval.value < current_node.h || task.is_goal(next);
        paths.nodes.push_back(std::move(child));
        if (better) {
          found = static_cast<std::int64_t>(paths.nodes.size() - 1);
          break;
        }
      }
    }
    if (found < 0) {
      if (!options.fallback) {
        result.note = "enforced hill climbing failed at h=" + std::to_string(current_node.h) +
                      (plateau_too_large ? " (plateau evaluation budget)" : "");
        // Incomplete: failing EHC proves nothing, so it is a limit, not unsolvability.
        result.limit_reached = "ehc-failed";
        return done(SearchStatus::limit);
      }
      GbfsOptions fallback;
      fallback.limits = options.limits;
      SearchResult r = detail::greedy_best_first(task, evaluator, fallback, guard);
      r.note = "enforced hill climbing failed at h=" + std::to_string(current_node.h) +
               (plateau_too_large ? " (plateau evaluation budget)" : "") + "; best-first search from the start";
      r.initial_h = result.initial_h;
      return r;
    }
    std::vector<OperatorId> step;
    for (auto n = found; n > 0; n = paths.nodes[static_cast<std::size_t>(n)].parent) step.push_back(paths.nodes[static_cast<std::size_t>(n)].via);
    paths.committed.insert(paths.committed.end(), step.rbegin(), step.rend());
    PlateauNode& chosen = paths.nodes[static_cast<std::size_t>(found)];
    seen.get(chosen.state, current);
    current_g = chosen.g;
    current_preferred.assign(pool.begin() + chosen.preferred_begin, pool.begin() + chosen.preferred_end);
    current_node = std::move(chosen);
  }
  result.plan = paths.committed;
  result.cost = 0;
  for (OperatorId o : result.plan) result.cost += task.op(o).cost;
  return done(SearchStatus::solved);
}

}  // namespace explica::planner
