#include "planner/heuristics/lm_cut.hpp"

#include <algorithm>
#include <functional>

namespace explica::planner {

LmCut::LmCut(const Task& task) : task_(task) {
  const auto num_facts = static_cast<std::int32_t>(task.num_facts());
  init_prop_ = num_facts;
  goal_prop_ = num_facts + 1;
  const std::size_t num_props = task.num_facts() + 2;
  precondition_of_.resize(num_props);
  achievers_.resize(num_props);
  for (OperatorId o = 0; o < static_cast<OperatorId>(task.num_operators()); ++o) {
    const Operator& op = task.op(o);
    RelaxedOp r;
    r.pre.assign(op.pre.begin(), op.pre.end());
    if (r.pre.empty()) r.pre.push_back(init_prop_);  // every operator needs a trigger
    r.eff.assign(op.add.begin(), op.add.end());
    r.base_cost = op.cost;
    ops_.push_back(std::move(r));
  }
  goal_op_ = static_cast<std::int32_t>(ops_.size());
  ops_.emplace_back();  // its preconditions are the goal of each call
  ops_.back().eff.push_back(goal_prop_);
  for (std::size_t o = 0; o < ops_.size(); ++o) {
    for (auto p : ops_[o].pre) precondition_of_[static_cast<std::size_t>(p)].push_back(static_cast<std::int32_t>(o));
    for (auto e : ops_[o].eff) achievers_[static_cast<std::size_t>(e)].push_back(static_cast<std::int32_t>(o));
  }
  prop_cost_.assign(num_props, kInfiniteCost);
  in_zone_.assign(num_props, 0);
  reached_.assign(num_props, 0);
  in_cut_.assign(ops_.size(), 0);
  std::int64_t max_cost = 0;
  for (const auto& op : task.operators()) max_cost = std::max(max_cost, op.cost);
  const std::int64_t bound = (max_cost + 1) * static_cast<std::int64_t>(num_props + 1);
  use_buckets_ = bound <= (std::int64_t{1} << 20);
  if (use_buckets_) buckets_.resize(static_cast<std::size_t>(bound) + 1);
}

void LmCut::clear_queue() {
  heap_.clear();
  if (bucket_count_) {
    for (auto& b : buckets_) b.clear();
  }
  bucket_pos_ = 0;
  bucket_count_ = 0;
}

bool LmCut::pop(std::int64_t& cost, std::int32_t& prop) {
  if (use_buckets_) {
    if (bucket_count_ == 0) return false;
    while (buckets_[bucket_pos_].empty()) ++bucket_pos_;
    cost = static_cast<std::int64_t>(bucket_pos_);
    prop = buckets_[bucket_pos_].back();
    buckets_[bucket_pos_].pop_back();
    --bucket_count_;
    return true;
  }
  if (heap_.empty()) return false;
  std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
  cost = heap_.back().first;
  prop = heap_.back().second;
  heap_.pop_back();
  return true;
}

void LmCut::push(std::int32_t prop, std::int64_t cost) {
  auto& c = prop_cost_[static_cast<std::size_t>(prop)];
  if (cost >= c) return;
  c = cost;
  if (use_buckets_) {
    auto b = static_cast<std::size_t>(cost);
    buckets_[b].push_back(prop);
    if (b < bucket_pos_) bucket_pos_ = b;
    ++bucket_count_;
    return;
  }
  heap_.emplace_back(cost, prop);
  std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
}

void LmCut::enqueue_state(const State& s) {
  push(init_prop_, 0);
  for_each_fact(s, [&](FactId f) { push(f, 0); });
}

void LmCut::hmax_exploration(const State& s) {
  std::fill(prop_cost_.begin(), prop_cost_.end(), kInfiniteCost);
  for (auto& op : ops_) {
    op.unsatisfied = static_cast<std::int32_t>(op.pre.size());
    op.supporter = -1;
  }
  clear_queue();
  enqueue_state(s);
  std::int64_t c;
  std::int32_t p;
  while (pop(c, p)) {
    if (c > prop_cost_[static_cast<std::size_t>(p)]) continue;
    for (auto o : precondition_of_[static_cast<std::size_t>(p)]) {
      RelaxedOp& op = ops_[static_cast<std::size_t>(o)];
      if (--op.unsatisfied == 0) {
        op.supporter = p;  // popped last, so a most costly precondition
        op.supporter_cost = c;
        for (auto e : op.eff) push(e, c + op.cost);
      }
    }
  }
}

void LmCut::set_supporter_to_costliest(RelaxedOp& op) {
  std::int64_t best = -1;
  for (auto p : op.pre) {
    std::int64_t c = prop_cost_[static_cast<std::size_t>(p)];
    if (c > best) best = c, op.supporter = p;
  }
  op.supporter_cost = best;
}

void LmCut::hmax_incremental() {
  clear_queue();
  for (auto o : cut_) {
    const RelaxedOp& op = ops_[static_cast<std::size_t>(o)];
    for (auto e : op.eff) push(e, op.supporter_cost + op.cost);
  }
  std::int64_t c;
  std::int32_t p;
  while (pop(c, p)) {
    if (c != prop_cost_[static_cast<std::size_t>(p)]) continue;
    for (auto o : precondition_of_[static_cast<std::size_t>(p)]) {
      RelaxedOp& op = ops_[static_cast<std::size_t>(o)];
      if (op.supporter != p) continue;
      const std::int64_t old_cost = op.supporter_cost;
      if (old_cost <= c) continue;
      set_supporter_to_costliest(op);
      if (op.supporter_cost != old_cost)
        for (auto e : op.eff) push(e, op.supporter_cost + op.cost);
    }
  }
}

std::int64_t LmCut::value(const State& s, const Goal* goal) {
  const Goal& g = goal ? *goal : task_.goal();
  if (g.impossible) return kInfiniteCost;
  if (g.facts.empty()) return 0;
  // Point the goal operator at this call's goal.
  RelaxedOp& goal_op = ops_[static_cast<std::size_t>(goal_op_)];
  for (auto p : goal_op.pre) {
    auto& list = precondition_of_[static_cast<std::size_t>(p)];
    list.erase(std::remove(list.begin(), list.end(), goal_op_), list.end());
  }
  goal_op.pre.assign(g.facts.begin(), g.facts.end());
  for (auto p : goal_op.pre) precondition_of_[static_cast<std::size_t>(p)].push_back(goal_op_);
  for (auto& op : ops_) op.cost = op.base_cost;

  std::int64_t h = 0;
  hmax_exploration(s);
  for (;;) {
    const std::int64_t goal_cost = prop_cost_[static_cast<std::size_t>(goal_prop_)];
    if (goal_cost == kInfiniteCost) return kInfiniteCost;
    if (goal_cost == 0) return h;
    // Goal zone: props from which the goal is reached through zero-cost supporters.
    for (auto p : zone_list_) in_zone_[static_cast<std::size_t>(p)] = 0;
    zone_list_.clear();
    stack_.clear();
    stack_.push_back(goal_prop_);
    in_zone_[static_cast<std::size_t>(goal_prop_)] = 1;
    zone_list_.push_back(goal_prop_);
    while (!stack_.empty()) {
      auto p = stack_.back();
      stack_.pop_back();
      for (auto o : achievers_[static_cast<std::size_t>(p)]) {
        const RelaxedOp& op = ops_[static_cast<std::size_t>(o)];
        if (op.cost != 0 || op.supporter < 0) continue;
        if (!in_zone_[static_cast<std::size_t>(op.supporter)]) {
          in_zone_[static_cast<std::size_t>(op.supporter)] = 1;
          zone_list_.push_back(op.supporter);
          stack_.push_back(op.supporter);
        }
      }
    }
    // Forward from the state through supporters, stopping at operators that enter the zone: the cut.
    for (auto p : reached_list_) reached_[static_cast<std::size_t>(p)] = 0;
    reached_list_.clear();
    cut_.clear();
    stack_.clear();
    auto reach = [&](std::int32_t p) {
      if (!reached_[static_cast<std::size_t>(p)] && !in_zone_[static_cast<std::size_t>(p)]) {
        reached_[static_cast<std::size_t>(p)] = 1;
        reached_list_.push_back(p);
        stack_.push_back(p);
      }
    };
    reach(init_prop_);
    for_each_fact(s, [&](FactId f) { reach(f); });
    while (!stack_.empty()) {
      auto p = stack_.back();
      stack_.pop_back();
      for (auto o : precondition_of_[static_cast<std::size_t>(p)]) {
        const RelaxedOp& op = ops_[static_cast<std::size_t>(o)];
        if (op.supporter != p) continue;
        bool enters_zone = false;
        for (auto e : op.eff) enters_zone |= in_zone_[static_cast<std::size_t>(e)] != 0;
        if (enters_zone) {
          if (!in_cut_[static_cast<std::size_t>(o)]) {
            in_cut_[static_cast<std::size_t>(o)] = 1;
            cut_.push_back(o);
          }
        } else {
          for (auto e : op.eff) reach(e);
        }
      }
    }
    std::int64_t cut_cost = kInfiniteCost;
    for (auto o : cut_) cut_cost = std::min(cut_cost, ops_[static_cast<std::size_t>(o)].cost);
    for (auto o : cut_) {
      ops_[static_cast<std::size_t>(o)].cost -= cut_cost;
      in_cut_[static_cast<std::size_t>(o)] = 0;
    }
    if (cut_.empty() || cut_cost <= 0) return h;  // cannot happen with a sound zone; avoids looping forever
    h += cut_cost;
    hmax_incremental();
  }
}

}  // namespace explica::planner
