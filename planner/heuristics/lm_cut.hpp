#pragma once
// LM-cut (Helmert & Domshlak 2009): the admissible heuristic of the cost-optimal configuration.
// One object per thread (scratch arrays are reused); optional alternative goal as elsewhere.
#include <cstdint>
#include <vector>

#include "planner/heuristics/relaxed_exploration.hpp"

namespace explica::planner {

class LmCut {
 public:
  explicit LmCut(const Task& task);
  // Sum of the cut costs; kInfiniteCost for a relaxed dead end.
  std::int64_t value(const State& s, const Goal* goal = nullptr);

 private:
  struct RelaxedOp {
    std::vector<std::int32_t> pre, eff;
    std::int64_t base_cost = 0, cost = 0;
    std::int32_t unsatisfied = 0;
    std::int32_t supporter = -1;
    std::int64_t supporter_cost = 0;
  };
  void hmax_exploration(const State& s);
  // After a cut lowered operator costs, only costs downstream of the cut can drop: repair them.
  void hmax_incremental();
  void set_supporter_to_costliest(RelaxedOp& op);
  void push(std::int32_t prop, std::int64_t cost);
  void enqueue_state(const State& s);

  const Task& task_;
  std::int32_t init_prop_, goal_prop_, goal_op_;
  std::vector<RelaxedOp> ops_;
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
