#include "planner/heuristics/lm_cut.hpp"

#include <algorithm>
#include <functional>

namespace explica::planner {

namespace {
std::size_t at(std::int32_t index) { return static_cast<std::size_t>(index); }
}  // namespace

LmCut::LmCut(const Task& task) : task_(task) {
  const auto num_facts = static_cast<std::int32_t>(task.num_facts());
  init_prop_ = num_facts;
  goal_prop_ = num_facts + 1;
  const std::size_t num_props = task.num_facts() + 2;
  const std::size_t num_ops = task.num_operators() + 1;
  goal_op_ = static_cast<std::int32_t>(task.num_operators());
  precondition_of_.resize(num_props);
  achievers_.resize(num_props);
  precondition_begin_.push_back(0);
  effect_begin_.push_back(0);
  for (OperatorId o = 0; o < static_cast<OperatorId>(task.num_operators()); ++o) {
    const Operator& op = task.op(o);
    if (op.pre.empty()) preconditions_.push_back(init_prop_);  // every operator needs a trigger
    preconditions_.insert(preconditions_.end(), op.pre.begin(), op.pre.end());
    effects_.insert(effects_.end(), op.add.begin(), op.add.end());
    precondition_begin_.push_back(static_cast<std::uint32_t>(preconditions_.size()));
    effect_begin_.push_back(static_cast<std::uint32_t>(effects_.size()));
    base_cost_.push_back(op.cost);
  }
  effects_.push_back(goal_prop_);  // the goal operator
  effect_begin_.push_back(static_cast<std::uint32_t>(effects_.size()));
  base_cost_.push_back(0);
  cost_.assign(num_ops, 0);
  supporter_cost_.assign(num_ops, 0);
  unsatisfied_.assign(num_ops, 0);
  supporter_.assign(num_ops, -1);
  next_supported_.assign(num_ops, -1);
  previous_supported_.assign(num_ops, -1);
  first_supported_.assign(num_props, -1);
  for (std::int32_t o = 0; o < goal_op_; ++o)
    for (auto p : preconditions(o)) precondition_of_[at(p)].push_back(o);
  for (std::int32_t o = 0; o <= goal_op_; ++o)
    for (auto e : effects(o)) achievers_[at(e)].push_back(o);
  prop_cost_.assign(num_props, kInfiniteCost);
  in_zone_.assign(num_props, 0);
  reached_.assign(num_props, 0);
  in_cut_.assign(num_ops, 0);
  std::int64_t max_cost = 0;
  for (const auto& op : task.operators()) max_cost = std::max(max_cost, op.cost);
  const std::int64_t bound = (max_cost + 1) * static_cast<std::int64_t>(num_props + 1);
  use_buckets_ = bound <= (std::int64_t{1} << 20);
  if (use_buckets_) buckets_.resize(static_cast<std::size_t>(bound) + 1);
}

std::span<const std::int32_t> LmCut::preconditions(std::int32_t op) const {
  if (op == goal_op_) return goal_preconditions_;
  return {preconditions_.data() + precondition_begin_[at(op)], preconditions_.data() + precondition_begin_[at(op) + 1]};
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
  auto& c = prop_cost_[at(prop)];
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
  for (std::int32_t o = 0; o <= goal_op_; ++o) unsatisfied_[at(o)] = static_cast<std::int32_t>(preconditions(o).size());
  std::fill(supporter_.begin(), supporter_.end(), -1);
  std::fill(first_supported_.begin(), first_supported_.end(), -1);
  clear_queue();
  enqueue_state(s);
  std::int64_t c;
  std::int32_t p;
  while (pop(c, p)) {
    if (c > prop_cost_[at(p)]) continue;
    for (auto o : precondition_of_[at(p)]) {
      if (--unsatisfied_[at(o)] == 0) {
        set_supporter(o, p);  // popped last, so a most costly precondition
        supporter_cost_[at(o)] = c;
        for (auto e : effects(o)) push(e, c + cost_[at(o)]);
      }
    }
  }
}

void LmCut::set_supporter(std::int32_t op, std::int32_t prop) {
  const std::int32_t old = supporter_[at(op)];
  if (old == prop) return;
  if (old >= 0) {
    const std::int32_t previous = previous_supported_[at(op)], next = next_supported_[at(op)];
    if (previous >= 0) next_supported_[at(previous)] = next;
    else first_supported_[at(old)] = next;
    if (next >= 0) previous_supported_[at(next)] = previous;
  }
  supporter_[at(op)] = prop;
  previous_supported_[at(op)] = -1;
  next_supported_[at(op)] = first_supported_[at(prop)];
  if (next_supported_[at(op)] >= 0) previous_supported_[at(next_supported_[at(op)])] = op;
  first_supported_[at(prop)] = op;
}

// Keeps the current supporter unless a precondition costs strictly more (Fast Downward's
// update_h_max_supporter): which of several equally costly preconditions supports an operator
// decides the later cuts, and so h (blocks 12-0: 171,366 expansions with the first costliest in
// precondition order, as FD's tie-breaking gives fewer).
void LmCut::set_supporter_to_costliest(std::int32_t op) {
  std::int32_t costliest = supporter_[at(op)];
  std::int64_t best = costliest >= 0 ? prop_cost_[at(costliest)] : -1;
  for (auto p : preconditions(op)) {
    const std::int64_t c = prop_cost_[at(p)];
    if (c > best) best = c, costliest = p;
  }
  set_supporter(op, costliest);
  supporter_cost_[at(op)] = best;
}

void LmCut::hmax_incremental() {
  clear_queue();
  for (auto o : cut_)
    for (auto e : effects(o)) push(e, supporter_cost_[at(o)] + cost_[at(o)]);
  std::int64_t c;
  std::int32_t p;
  while (pop(c, p)) {
    if (c != prop_cost_[at(p)]) continue;
    // set_supporter_to_costliest may move o to another prop's list, so step on first.
    for (std::int32_t o = first_supported_[at(p)], next; o >= 0; o = next) {
      next = next_supported_[at(o)];
      const std::int64_t old_cost = supporter_cost_[at(o)];
      if (old_cost <= c) continue;
      set_supporter_to_costliest(o);
      if (supporter_cost_[at(o)] != old_cost)
        for (auto e : effects(o)) push(e, supporter_cost_[at(o)] + cost_[at(o)]);
    }
  }
}

// Goal zone: the props from which the goal is reached through zero-cost supporters.
void LmCut::mark_goal_zone() {
  for (auto p : zone_list_) in_zone_[at(p)] = 0;
  zone_list_.clear();
  stack_.clear();
  stack_.push_back(goal_prop_);
  in_zone_[at(goal_prop_)] = 1;
  zone_list_.push_back(goal_prop_);
  while (!stack_.empty()) {
    const auto p = stack_.back();
    stack_.pop_back();
    for (auto o : achievers_[at(p)]) {
      const std::int32_t supporter = supporter_[at(o)];
      if (cost_[at(o)] != 0 || supporter < 0 || in_zone_[at(supporter)]) continue;
      in_zone_[at(supporter)] = 1;
      zone_list_.push_back(supporter);
      stack_.push_back(supporter);
    }
  }
}

// Forward from the state through supporters, stopping at operators that enter the zone: the cut.
void LmCut::find_cut(const State& s) {
  for (auto p : reached_list_) reached_[at(p)] = 0;
  reached_list_.clear();
  cut_.clear();
  stack_.clear();
  const auto reach = [&](std::int32_t p) {
    if (!reached_[at(p)] && !in_zone_[at(p)]) {
      reached_[at(p)] = 1;
      reached_list_.push_back(p);
      stack_.push_back(p);
    }
  };
  reach(init_prop_);
  for_each_fact(s, [&](FactId f) { reach(f); });
  while (!stack_.empty()) {
    const auto p = stack_.back();
    stack_.pop_back();
    for (std::int32_t o = first_supported_[at(p)]; o >= 0; o = next_supported_[at(o)]) {
      const auto eff = effects(o);
      const bool enters_zone = std::any_of(eff.begin(), eff.end(), [&](std::int32_t e) { return in_zone_[at(e)] != 0; });
      if (enters_zone) {
        if (!in_cut_[at(o)]) {
          in_cut_[at(o)] = 1;
          cut_.push_back(o);
        }
      } else {
        for (auto e : eff) reach(e);
      }
    }
  }
}

std::int64_t LmCut::value(const State& s, const Goal* goal) {
  const Goal& g = goal ? *goal : task_.goal();
  if (g.impossible) return kInfiniteCost;
  if (g.facts.empty()) return 0;
  // Point the goal operator at this call's goal.
  for (auto p : goal_preconditions_) {
    auto& list = precondition_of_[at(p)];
    list.erase(std::remove(list.begin(), list.end(), goal_op_), list.end());
  }
  goal_preconditions_.assign(g.facts.begin(), g.facts.end());
  for (auto p : goal_preconditions_) precondition_of_[at(p)].push_back(goal_op_);
  std::copy(base_cost_.begin(), base_cost_.end(), cost_.begin());

  std::int64_t h = 0;
  hmax_exploration(s);
  for (;;) {
    const std::int64_t goal_cost = prop_cost_[at(goal_prop_)];
    if (goal_cost == kInfiniteCost) return kInfiniteCost;
    if (goal_cost == 0) return h;
    mark_goal_zone();
    find_cut(s);
    std::int64_t cut_cost = kInfiniteCost;
    for (auto o : cut_) cut_cost = std::min(cut_cost, cost_[at(o)]);
    for (auto o : cut_) {
      cost_[at(o)] -= cut_cost;
      in_cut_[at(o)] = 0;
    }
    if (cut_.empty() || cut_cost <= 0) return h;  // cannot happen with a sound zone; avoids looping forever
    h += cut_cost;
    hmax_incremental();
  }
}

}  // namespace explica::planner
