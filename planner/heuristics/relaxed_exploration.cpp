#include "planner/heuristics/relaxed_exploration.hpp"

#include <algorithm>
#include <functional>

namespace explica::planner {

RelaxedExploration::RelaxedExploration(const Task& task)
    : task_(task),
      precondition_of_(task.num_facts()),
      achievers_(task.num_facts()),
      fact_cost_(task.num_facts(), kInfiniteCost),
      op_accumulated_(task.num_operators(), 0),
      supporter_(task.num_facts(), kNoOperator),
      op_unsatisfied_(task.num_operators(), 0),
      settled_(task.num_facts(), 0),
      goal_mark_(task.num_facts(), 0),
      needed_(task.num_facts(), 0),
      op_marked_(task.num_operators(), 0) {
  for (OperatorId o = 0; o < static_cast<OperatorId>(task.num_operators()); ++o) {
    const Operator& op = task.op(o);
    for (FactId f : op.pre) precondition_of_[static_cast<std::size_t>(f)].push_back(o);
    for (FactId f : op.add) achievers_[static_cast<std::size_t>(f)].push_back(o);
    if (op.pre.empty()) without_preconditions_.push_back(o);
    precondition_count_.push_back(static_cast<std::int32_t>(op.pre.size()));
  }
}

void RelaxedExploration::trigger(OperatorId o, std::int64_t precondition_cost, bool unit_cost) {
  const Operator& op = task_.op(o);
  const std::int64_t cost = precondition_cost + (unit_cost ? 1 : op.cost);
  for (FactId f : op.add) {
    auto& c = fact_cost_[static_cast<std::size_t>(f)];
    if (cost < c) {
      c = cost;
      supporter_[static_cast<std::size_t>(f)] = o;
      heap_.emplace_back(cost, f);
      std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
    }
  }
}

bool RelaxedExploration::explore(const State& s, const Goal& goal, Combine combine, bool unit_cost) {
  std::fill(fact_cost_.begin(), fact_cost_.end(), kInfiniteCost);
  std::fill(supporter_.begin(), supporter_.end(), kNoOperator);
  std::fill(settled_.begin(), settled_.end(), 0);
  std::fill(op_accumulated_.begin(), op_accumulated_.end(), 0);
  std::copy(precondition_count_.begin(), precondition_count_.end(), op_unsatisfied_.begin());
  std::size_t open_goals = 0;
  for (FactId g : goal.facts) {
    if (!goal_mark_[static_cast<std::size_t>(g)]) ++open_goals;
    goal_mark_[static_cast<std::size_t>(g)] = 1;
  }
  if (combine == Combine::max && unit_cost)
    explore_layers(s, open_goals);
  else
    explore_costs(s, combine, unit_cost, open_goals);
  for (FactId g : goal.facts) goal_mark_[static_cast<std::size_t>(g)] = 0;
  return open_goals == 0;
}

// Dijkstra over facts by cost (h_max, h_add), a binary heap.
void RelaxedExploration::explore_costs(const State& s, Combine combine, bool unit_cost, std::size_t& open_goals) {
  heap_.clear();
  for_each_fact(s, [&](FactId f) {
    fact_cost_[static_cast<std::size_t>(f)] = 0;
    heap_.emplace_back(0, f);
  });
  std::make_heap(heap_.begin(), heap_.end(), std::greater<>());
  for (OperatorId o : without_preconditions_) trigger(o, 0, unit_cost);
  while (!heap_.empty() && open_goals > 0) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    auto [c, f] = heap_.back();
    heap_.pop_back();
    auto fi = static_cast<std::size_t>(f);
    if (settled_[fi] || c > fact_cost_[fi]) continue;
    settled_[fi] = 1;
    if (goal_mark_[fi]) --open_goals;
    for (OperatorId o : precondition_of_[fi]) {
      auto oi = static_cast<std::size_t>(o);
      op_accumulated_[oi] = combine == Combine::add ? op_accumulated_[oi] + c : std::max(op_accumulated_[oi], c);
      if (--op_unsatisfied_[oi] == 0) trigger(o, op_accumulated_[oi], unit_cost);
    }
  }
}

// FF's relaxed planning graph (h_max with unit costs): breadth first, one layer after the other,
// no heap.  What h_ff_layered reads is the same as the heap's: the first layer of every fact up to
// the goal's last layer, and the operators of the layers below it (all settled before the search
// stops at the last goal), whatever order the facts of one layer are taken in.
void RelaxedExploration::explore_layers(const State& s, std::size_t& open_goals) {
  layer_.clear();
  next_layer_.clear();
  for_each_fact(s, [&](FactId f) {
    fact_cost_[static_cast<std::size_t>(f)] = 0;
    layer_.push_back(f);
  });
  auto reach = [&](OperatorId o, std::int64_t cost) {
    for (FactId f : task_.op(o).add) {
      auto& c = fact_cost_[static_cast<std::size_t>(f)];
      if (cost < c) {
        c = cost;
        supporter_[static_cast<std::size_t>(f)] = o;
        next_layer_.push_back(f);
      }
    }
  };
  for (OperatorId o : without_preconditions_) reach(o, 1);
  for (std::int64_t c = 0; !layer_.empty() && open_goals > 0; ++c) {
    for (std::size_t k = 0; k < layer_.size() && open_goals > 0; ++k) {
      const auto fi = static_cast<std::size_t>(layer_[k]);
      if (settled_[fi] || fact_cost_[fi] != c) continue;
      settled_[fi] = 1;
      if (goal_mark_[fi]) --open_goals;
      for (OperatorId o : precondition_of_[fi]) {
        auto oi = static_cast<std::size_t>(o);
        op_accumulated_[oi] = c;  // facts come in ascending layers: the last precondition is the costliest
        if (--op_unsatisfied_[oi] == 0) reach(o, c + 1);
      }
    }
    layer_.swap(next_layer_);
    next_layer_.clear();
  }
}

std::int64_t RelaxedExploration::h_max(const State& s, const Goal* goal) {
  const Goal& g = goal ? *goal : task_.goal();
  if (g.impossible || !explore(s, g, Combine::max)) return kInfiniteCost;
  std::int64_t h = 0;
  for (FactId f : g.facts) h = std::max(h, fact_cost_[static_cast<std::size_t>(f)]);
  return h;
}

std::int64_t RelaxedExploration::h_add(const State& s, const Goal* goal) {
  const Goal& g = goal ? *goal : task_.goal();
  if (g.impossible || !explore(s, g, Combine::add)) return kInfiniteCost;
  std::int64_t h = 0;
  for (FactId f : g.facts) h += fact_cost_[static_cast<std::size_t>(f)];
  return h;
}

void RelaxedExploration::collect(FactId f, const State& s, RelaxedPlan& plan) {
  auto fi = static_cast<std::size_t>(f);
  if (s.test(f) || needed_[fi]) return;
  needed_[fi] = 1;
  OperatorId o = supporter_[fi];
  for (FactId p : task_.op(o).pre) collect(p, s, plan);
  if (!op_marked_[static_cast<std::size_t>(o)]) {
    op_marked_[static_cast<std::size_t>(o)] = 1;
    plan.operators.push_back(o);
    plan.cost += task_.op(o).cost;
  }
}

bool RelaxedExploration::start_relaxed_plan(const State& s, const Goal& goal, Combine combine, bool unit_cost,
                                            RelaxedPlan& plan) {
  plan.cost = 0;
  plan.operators.clear();
  plan.helpful.clear();
  if (goal.impossible || !explore(s, goal, combine, unit_cost)) {
    plan.cost = kInfiniteCost;
    return false;
  }
  return true;
}

std::int64_t RelaxedExploration::h_ff(const State& s, const Goal* goal, RelaxedPlan* out, bool want_helpful) {
  const Goal& g = goal ? *goal : task_.goal();
  RelaxedPlan local;
  RelaxedPlan& plan = out ? *out : local;
  if (!start_relaxed_plan(s, g, Combine::add, false, plan)) return kInfiniteCost;
  for (FactId f : g.facts) collect(f, s, plan);
  for (OperatorId o : plan.operators) {
    for (FactId f : task_.op(o).add) {
      if (!needed_[static_cast<std::size_t>(f)] || !want_helpful) continue;
      for (OperatorId a : achievers_[static_cast<std::size_t>(f)])
        if (task_.applicable(a, s)) plan.helpful.push_back(a);
    }
  }
  // Clear marks through what was marked, so the cost stays proportional to the relaxed plan.
  for (OperatorId o : plan.operators) {
    op_marked_[static_cast<std::size_t>(o)] = 0;
    for (FactId f : task_.op(o).add) needed_[static_cast<std::size_t>(f)] = 0;
  }
  std::sort(plan.helpful.begin(), plan.helpful.end());
  plan.helpful.erase(std::unique(plan.helpful.begin(), plan.helpful.end()), plan.helpful.end());
  return plan.cost;
}

std::int64_t RelaxedExploration::h_ff_layered(const State& s, const Goal* goal, RelaxedPlan* out, bool want_helpful) {
  const Goal& g = goal ? *goal : task_.goal();
  RelaxedPlan local;
  RelaxedPlan& plan = out ? *out : local;
  if (!start_relaxed_plan(s, g, Combine::max, true, plan)) return kInfiniteCost;
  // fact_cost_ is now the fact's first layer; an operator's layer is its costliest precondition's.
  auto layer = [&](FactId f) { return fact_cost_[static_cast<std::size_t>(f)]; };
  auto op_layer = [&](OperatorId o) { return op_accumulated_[static_cast<std::size_t>(o)]; };
  std::int64_t top = 0;
  for (FactId f : g.facts) top = std::max(top, layer(f));
  if (goals_at_layer_.size() < static_cast<std::size_t>(top) + 1) goals_at_layer_.resize(static_cast<std::size_t>(top) + 1);
  for (auto& l : goals_at_layer_) l.clear();
  true_at_.assign(task_.num_facts(), -1);
  // needed_ is FF's goal mark: every goal and selected precondition, at every layer (layer 0 too:
  // the helpful actions' order counts the marked facts an action deletes).
  auto add_goal = [&](FactId f) {
    auto fi = static_cast<std::size_t>(f);
    if (needed_[fi]) return;
    needed_[fi] = 1;
    goals_at_layer_[static_cast<std::size_t>(layer(f))].push_back(f);
  };
  for (FactId f : g.facts) add_goal(f);
  chosen_.clear();
  for (std::int64_t i = top; i >= 1; --i) {
    for (std::size_t k = 0; k < goals_at_layer_[static_cast<std::size_t>(i)].size(); ++k) {
      FactId f = goals_at_layer_[static_cast<std::size_t>(i)][k];
      // FF 2.3 (relax.c, achieve_goals) skips a goal added by an operator already chosen at this
      // layer only; the JAIR paper's marks at layers i and i - 1 are not what FF 2.3 runs.
      if (true_at_[static_cast<std::size_t>(f)] == i) continue;
      OperatorId best = kNoOperator;
      std::int64_t best_difficulty = kInfiniteCost;
      // Ties go to the highest operator id: FF 2.3's first in its (reversed) action order.
      const auto& achievers = achievers_[static_cast<std::size_t>(f)];
      for (auto it = achievers.rbegin(); it != achievers.rend(); ++it) {
        const OperatorId o = *it;
        if (op_unsatisfied_[static_cast<std::size_t>(o)] != 0 || op_layer(o) != i - 1) continue;
        std::int64_t difficulty = 0;
        for (FactId p : task_.op(o).pre) difficulty += layer(p);
        if (difficulty < best_difficulty) best_difficulty = difficulty, best = o;
      }
      if (best == kNoOperator || op_marked_[static_cast<std::size_t>(best)]) continue;
      op_marked_[static_cast<std::size_t>(best)] = 1;
      chosen_.emplace_back(i - 1, best);
      for (FactId p : task_.op(best).pre)
        if (true_at_[static_cast<std::size_t>(p)] != i) add_goal(p);
      for (FactId a : task_.op(best).add) true_at_[static_cast<std::size_t>(a)] = i;
    }
  }
  std::stable_sort(chosen_.begin(), chosen_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto [l, o] : chosen_) {
    plan.operators.push_back(o);
    op_marked_[static_cast<std::size_t>(o)] = 0;
  }
  plan.cost = static_cast<std::int64_t>(plan.operators.size());
  if (want_helpful && top >= 1) collect_helpful_in_ff_order(s, plan);
  for (std::int64_t i = 0; i <= top; ++i)
    for (FactId f : goals_at_layer_[static_cast<std::size_t>(i)]) needed_[static_cast<std::size_t>(f)] = 0;
  return plan.cost;
}

void RelaxedExploration::collect_helpful_in_ff_order(const State& s, RelaxedPlan& plan) {
  // The layer-0 achievers of the layer-1 goals, in the order the goals come and, per goal, in
  // descending operator id: FF 2.3 keeps its actions in a list built by prepending, the reverse
  // of the order it instantiates them in, which is explica's id order...
  auto op_layer = [&](OperatorId o) { return op_accumulated_[static_cast<std::size_t>(o)]; };
  for (FactId f : goals_at_layer_[1])
    for (auto it = achievers_[static_cast<std::size_t>(f)].rbegin(); it != achievers_[static_cast<std::size_t>(f)].rend(); ++it)
      if (const OperatorId a = *it; op_unsatisfied_[static_cast<std::size_t>(a)] == 0 && op_layer(a) == 0 && !op_marked_[static_cast<std::size_t>(a)] &&
          task_.applicable(a, s)) {
        op_marked_[static_cast<std::size_t>(a)] = 1;
        plan.helpful.push_back(a);
      }
  // ...then FF 2.3's order (relax.c, collect_H_info): fewer deleted goal marks first, and among
  // equals the later-collected first (FF's "prefer down under goals to upper goals").
  helpful_order_.clear();
  for (std::size_t k = plan.helpful.size(); k-- > 0;) {
    const OperatorId a = plan.helpful[k];
    op_marked_[static_cast<std::size_t>(a)] = 0;
    std::int64_t deleted = 0;
    for (FactId d : task_.op(a).del) deleted += needed_[static_cast<std::size_t>(d)];
    helpful_order_.emplace_back(deleted, a);
  }
  std::stable_sort(helpful_order_.begin(), helpful_order_.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t k = 0; k < helpful_order_.size(); ++k) plan.helpful[k] = helpful_order_[k].second;
}

}  // namespace explica::planner
