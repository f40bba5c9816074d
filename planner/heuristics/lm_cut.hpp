#pragma once
// LM-cut (Helmert & Domshlak 2009): the admissible heuristic of the cost-optimal configuration.
// One object per thread (scratch arrays are reused); optional alternative goal as elsewhere.
#include <cstdint>
#include <span>
#include <vector>

#include "planner/heuristics/relaxed_exploration.hpp"

namespace explica::planner {

class LmCut {
 public:
  explicit LmCut(const Task& task);
  // Sum of the cut costs; kInfiniteCost for a relaxed dead end.
  std::int64_t value(const State& s, const Goal* goal = nullptr);

 private:
  // Relaxed operators are numbered 0..n-1 (the task's) and n (the goal operator, whose
  // preconditions are each call's goal); props are the facts, then init_prop_, goal_prop_.
  // Per-operator fields live in separate arrays: the cut search reads only supporter_ of every
  // operator it scans, and an 80-byte record per operator made that a cache line each.
  std::span<const std::int32_t> preconditions(std::int32_t op) const;
  std::span<const std::int32_t> effects(std::int32_t op) const {
    return {effects_.data() + effect_begin_[static_cast<std::size_t>(op)],
            effects_.data() + effect_begin_[static_cast<std::size_t>(op) + 1]};
  }
  void hmax_exploration(const State& s);
  // After a cut lowered operator costs, only costs downstream of the cut can drop: repair them.
  void hmax_incremental();
  void set_supporter_to_costliest(std::int32_t op);
  // supporter_[op] = prop, keeping the per-prop lists of supported operators that the cut
  // search walks (instead of every operator a prop is a precondition of).
  void set_supporter(std::int32_t op, std::int32_t prop);
  void push(std::int32_t prop, std::int64_t cost);
  void enqueue_state(const State& s);
  void mark_goal_zone();
  void find_cut(const State& s);

  const Task& task_;
  std::int32_t init_prop_, goal_prop_, goal_op_;
  std::vector<std::uint32_t> precondition_begin_, effect_begin_;  // CSR, goal operator's pre excluded
  std::vector<std::int32_t> preconditions_, effects_, goal_preconditions_;
  std::vector<std::int64_t> base_cost_, cost_, supporter_cost_;
  std::vector<std::int32_t> unsatisfied_, supporter_;
  std::vector<std::int32_t> first_supported_;                  // per prop, -1 = none
  std::vector<std::int32_t> next_supported_, previous_supported_;  // per operator, -1 = none
  std::vector<std::vector<std::int32_t>> precondition_of_, achievers_;
  std::vector<std::int64_t> prop_cost_;
  std::vector<char> in_zone_, reached_, in_cut_;
  std::vector<std::pair<std::int64_t, std::int32_t>> heap_;
  // Bucket queue by cost, used when h_max values are provably small (max cost x facts <= 2^20).
  bool use_buckets_ = false;
  std::vector<std::vector<std::int32_t>> buckets_;
  std::size_t bucket_pos_ = 0, bucket_count_ = 0;
  bool pop(std::int64_t& cost, std::int32_t& prop);
  void clear_queue();
  std::vector<std::int32_t> stack_, cut_, zone_list_, reached_list_;
};

}  // namespace explica::planner
