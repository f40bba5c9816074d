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
  }
}

void RelaxedExploration::trigger(OperatorId o, std::int64_t precondition_cost) {
  const Operator& op = task_.op(o);
  const std::int64_t cost = precondition_cost + op.cost;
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

bool RelaxedExploration::explore(const State& s, const Goal& goal, Combine combine) {
  std::fill(fact_cost_.begin(), fact_cost_.end(), kInfiniteCost);
  std::fill(supporter_.begin(), supporter_.end(), kNoOperator);
  std::fill(settled_.begin(), settled_.end(), 0);
  std::fill(op_accumulated_.begin(), op_accumulated_.end(), 0);
  for (std::size_t o = 0; o < op_unsatisfied_.size(); ++o)
    op_unsatisfied_[o] = static_cast<std::int32_t>(task_.op(static_cast<OperatorId>(o)).pre.size());
  heap_.clear();
  std::size_t open_goals = 0;
  for (FactId g : goal.facts) {
    if (!goal_mark_[static_cast<std::size_t>(g)]) ++open_goals;
    goal_mark_[static_cast<std::size_t>(g)] = 1;
  }
  for_each_fact(s, [&](FactId f) {
    fact_cost_[static_cast<std::size_t>(f)] = 0;
    heap_.emplace_back(0, f);
  });
  std::make_heap(heap_.begin(), heap_.end(), std::greater<>());
  for (OperatorId o : without_preconditions_) trigger(o, 0);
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
      if (--op_unsatisfied_[oi] == 0) trigger(o, op_accumulated_[oi]);
    }
  }
  for (FactId g : goal.facts) goal_mark_[static_cast<std::size_t>(g)] = 0;
  return open_goals == 0;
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

std::int64_t RelaxedExploration::h_ff(const State& s, const Goal* goal, RelaxedPlan* out, bool want_helpful) {
  const Goal& g = goal ? *goal : task_.goal();
  RelaxedPlan local;
  RelaxedPlan& plan = out ? *out : local;
  plan.cost = 0;
  plan.operators.clear();
  plan.helpful.clear();
  if (g.impossible || !explore(s, g, Combine::add)) {
    plan.cost = kInfiniteCost;
    return kInfiniteCost;
  }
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

}  // namespace explica::planner
