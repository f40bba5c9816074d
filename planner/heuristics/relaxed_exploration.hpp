#pragma once
// Delete-relaxation heuristics: h_max, h_add and h_FF (Hoffmann & Nebel 2001) with helpful actions.
//
// One object per thread: it keeps scratch arrays between calls so that an evaluation allocates
// nothing.  Every function takes an optional alternative goal (e.g. the human's public goal G);
// nullptr means the task's goal.  Negative preconditions and negative goals are ignored, as the
// delete relaxation does, so the values stay admissible (h_max) or informative (h_add, h_FF).
#include <cstdint>
#include <limits>
#include <vector>

#include "planner/task.hpp"

namespace explica::planner {

inline constexpr std::int64_t kInfiniteCost = std::numeric_limits<std::int64_t>::max() / 4;

struct RelaxedPlan {
  std::int64_t cost = 0;              // sum of operator costs: the h_FF value
  std::vector<OperatorId> operators;  // every precondition is achieved earlier or true in the state
  std::vector<OperatorId> helpful;    // FF's helpful actions: ascending (h_ff), FF 2.3's order (h_ff_layered)
};

class RelaxedExploration {
 public:
  explicit RelaxedExploration(const Task& task);

  std::int64_t h_max(const State& s, const Goal* goal = nullptr);
  std::int64_t h_add(const State& s, const Goal* goal = nullptr);
  // h_FF from h_add best supporters (Fast Downward's variant; ties go to the lower operator id).
  // Fills `plan` (may be nullptr) with the relaxed plan and, when want_helpful, FF's helpful
  // actions: operators applicable in `s` that add a fact the relaxed plan needs and `s` lacks
  // (the subgoals FF places at layer 1).  Returns kInfiniteCost for a relaxed dead end.
  std::int64_t h_ff(const State& s, const Goal* goal, RelaxedPlan* plan, bool want_helpful = true);

  // FF 2.3's own relaxed plan: unit-cost planning-graph layers, each goal achieved at its first
  // layer by the achiever of least difficulty (sum of precondition layers), a goal skipped when an
  // operator chosen at its layer adds it; helpful actions = operators applicable in `s` that add a
  // subgoal at layer 1, in FF 2.3's order (fewest deleted goals and subgoals first; enforced hill
  // climbing tries them in this order).  Goals are taken in the goal's order.  Ignores action
  // costs (plan->cost counts operators).
  std::int64_t h_ff_layered(const State& s, const Goal* goal, RelaxedPlan* plan, bool want_helpful = true);

  // Cost of a fact after the last call (kInfiniteCost when not reached before the search stopped).
  std::int64_t fact_cost(FactId f) const { return fact_cost_[static_cast<std::size_t>(f)]; }

 private:
  enum class Combine { max, add };
  // Dijkstra-style exploration; stops once every goal fact is settled.  Returns false when some
  // goal fact is unreachable.
  bool explore(const State& s, const Goal& goal, Combine combine, bool unit_cost = false);
  void explore_costs(const State& s, Combine combine, bool unit_cost, std::size_t& open_goals);
  void explore_layers(const State& s, std::size_t& open_goals);
  void trigger(OperatorId o, std::int64_t precondition_cost, bool unit_cost);
  void collect(FactId f, const State& s, RelaxedPlan& plan);
  // The start both relaxed-plan extractions share: an empty plan, then the exploration towards
  // the goal; false (plan cost infinite) when the goal is relaxed-unreachable.
  bool start_relaxed_plan(const State& s, const Goal& goal, Combine combine, bool unit_cost, RelaxedPlan& plan);
  void collect_helpful_in_ff_order(const State& s, RelaxedPlan& plan);

  const Task& task_;
  std::vector<std::vector<OperatorId>> precondition_of_, achievers_;
  std::vector<OperatorId> without_preconditions_;
  std::vector<std::int32_t> precondition_count_;  // by operator: op.pre.size(), copied into op_unsatisfied_
  std::vector<FactId> layer_, next_layer_;         // explore_layers' current and next layer
  std::vector<std::int64_t> fact_cost_, op_accumulated_;
  std::vector<OperatorId> supporter_;
  std::vector<std::int32_t> op_unsatisfied_;
  std::vector<char> settled_, goal_mark_, needed_, op_marked_;
  std::vector<std::pair<std::int64_t, FactId>> heap_;
  std::vector<std::vector<FactId>> goals_at_layer_;
  std::vector<std::int64_t> true_at_;  // layer i: marked true at layers i and i - 1 (FF's TRUE marks)
  std::vector<std::pair<std::int64_t, OperatorId>> chosen_, helpful_order_;
};

}  // namespace explica::planner
