#pragma once
// Observations of a plan for the CRF (paper §IV.A), one item per action a_0 .. a_N.
//
// Templates, chosen by name:
//   action         a=navigate                 the action's name            (paper)
//   action_args    aa=(navigate l0 l1)        the ground action            (paper)
//   state          s=(at l1)                  fluent atoms after a_0..a_i  (paper)
//   added/deleted  add=(at l1) del=(at l0)    what the action changed
//   lifted         la=(navigate * G) ls=(at G) goals_left=2
//                  objects named in the public goal G become G, the others *: invariant under
//                  renaming objects, so a model trained on permuted names generalises
//   goal_progress  hff=fell|same|rose          h_FF to the public goal G before vs after a_i
//   optimal_progress  opt=fell|same|rose  opt=fell&a=navigate
//                  the exact optimal plan cost to G (planner::ExactGoalDistance) before vs
//                  after a_i: the first rule of an explicability judgement, exactly
//   targets        near=load next=unload guess=load>unload opt=fell&near=load
//                  Tasks, found from the task structure alone: a schema is a mover when its
//                  effects feed its own preconditions (navigate); a target of state s is an
//                  operator of another schema that is relevant to the unachieved part of G in s
//                  (backward from G) and whose false preconditions movers alone can make true;
//                  its distance is the h_add cost of its preconditions.  near = the schema of the
//                  target, among those of s_{i-1} that a_i brought nearer, closest after a_i
//                  (tie when the closest are of several schemas, none when a_i brought none
//                  nearer).  next = the schema of the closest target once the current one is done:
//                  a_i itself when it is not a mover, else each closest near target reached by
//                  movers alone and applied.  guess = current>next, current being a_i's schema
//                  (or near for a mover), none when the optimal (else h_FF) cost to G did not fall.
//                  START gets next= from the initial state.
// "paper" = action,action_args,state; "ours" = every template.
// a_0 is the null START action: its item has a=START and the initial state's features.
// FF-EXPD featurizes a relaxed-plan suffix with action-only items (action, action_args, and
// the lifted action when lifted is on), since a relaxed plan has no real states.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "formats/records.hpp"
#include "planner/heuristics/relaxed_exploration.hpp"
#include "planner/search/exact_goal_distance.hpp"
#include "planner/task.hpp"

namespace explica::stages {

struct FeatureTemplates {
  bool action = true;
  bool action_args = true;
  bool state = true;
  bool added = false;
  bool deleted = false;
  bool lifted = false;
  bool goal_progress = false;
  bool optimal_progress = false;
  bool targets = false;

  // The per-task tables these templates read (PlanFeaturizer::SharedTables).
  bool uses_exploration() const { return goal_progress || targets; }
  bool uses_exact_distances() const { return optimal_progress || targets; }

  // "paper", "ours", or a comma list of template names; throws std::invalid_argument.
  static FeatureTemplates parse(std::string_view spec);
  std::string spec() const;  // canonical comma list, stored in FeatureSequence::templates
};

class PlanStepError : public std::runtime_error {
 public:
  PlanStepError(std::size_t step, const std::string& what)
      : std::runtime_error("step " + std::to_string(step) + ": " + what), step_(step) {}
  std::size_t step() const { return step_; }

 private:
  std::size_t step_;
};

class PlanFeaturizer {
 public:
  // `public_goal`: the human's goal G as atoms; the task's own goal is the robot's G'.
  PlanFeaturizer(const planner::Task& task, const std::vector<std::string>& public_goal, FeatureTemplates templates);
  // Tables built from a task's fact and operator ids alone, which a featurizer may be given
  // instead of building its own: built on `task` itself or on a task of the same structure (the
  // task a renamed copy was made from, planner::rename_objects), the exact distances for the same
  // public goal ids.  The permuted copies of a problem then share them instead of each exploring
  // and enumerating again (stages/featurize.hpp TaskTables).  Null members are built here.
  struct SharedTables {
    std::shared_ptr<planner::RelaxedExploration> exploration;  // scratch reused call to call
    std::shared_ptr<planner::ExactGoalDistance> exact;         // memo of exact distances
  };
  PlanFeaturizer(const planner::Task& task, const std::vector<std::string>& public_goal, FeatureTemplates templates,
                 SharedTables shared);

  // Items for a_0 .. a_N.  Throws PlanStepError for an unknown or inapplicable action.
  std::vector<formats::FeatureItem> featurize(const std::vector<std::string>& actions);
  std::vector<formats::FeatureItem> featurize(const std::vector<planner::OperatorId>& plan);

  formats::FeatureItem start_item(const planner::State& initial);
  formats::FeatureItem step_item(const planner::State& before, planner::OperatorId op, const planner::State& after);
  formats::FeatureItem action_only_item(planner::OperatorId op) const;
  // The same into `item`, reusing its vector's and strings' storage (FF-EXPD encodes one an
  // operator, on its first use in a search).
  void action_only_item(planner::OperatorId op, formats::FeatureItem& item) const;

  // True when step_item(before, op, after) is exactly action_only_item(op), then
  // added_attribute(f) for op's adds false in `before`, deleted_attribute(f) for its deletes true
  // in `before` and false in `after`, then state_attribute(f) for each fact of `after` in id
  // order (each template only when on, values 1): the templates action, action_args, added,
  // deleted and state.  FF-EXPD then encodes a step from ids cached per operator and fact.
  bool step_items_decompose() const;
  std::string state_attribute(planner::FactId f) const { return "s=" + task_.fact_name(f); }
  std::string added_attribute(planner::FactId f) const { return "add=" + task_.fact_name(f); }
  std::string deleted_attribute(planner::FactId f) const { return "del=" + task_.fact_name(f); }

  const FeatureTemplates& templates() const { return templates_; }
  const planner::Goal& public_goal() const { return public_goal_; }
  std::int64_t public_goal_distance(const planner::State& s);  // h_FF to G
  // goal_progress compares h_FF(G) after a step with the one before it, which the featurizer keeps
  // from its previous start_item / step_item (-1: none, computed from `before` then).  A caller
  // that featurizes steps out of order (FF-EXPD: each search node's step) saves the value after
  // an item and restores it before the next step from that state, instead of recomputing it.
  std::int64_t previous_goal_distance() const { return last_distance_; }
  void set_previous_goal_distance(std::int64_t distance) { last_distance_ = distance; }

 private:
  struct Target {
    planner::OperatorId op;
    std::int64_t cost;
  };
  void add_state_features(const planner::State& s, formats::FeatureItem& item);
  // Targets of `s` (see the header comment) with their distances in `s`.
  std::vector<Target> targets_of(const planner::State& s);
  // h_add cost of each operator's preconditions in `s`.
  std::vector<std::int64_t> precondition_costs(const planner::State& s, const std::vector<Target>& targets);
  // Schema name of the cheapest targets, "tie" when several schemas share the least cost, "none".
  std::string closest_schema(const std::vector<Target>& targets) const;
  // The state after reaching `op` with movers alone from `s` and applying it; nullopt if unreachable.
  std::optional<planner::State> done_state(const planner::State& s, planner::OperatorId op);
  std::int64_t optimal_distance(const planner::State& s);
  void add_target_features(const planner::State& before, planner::OperatorId op, const planner::State& after,
                           bool fell, formats::FeatureItem& item);
  std::string lifted(std::string_view ground_atom) const;
  void add(formats::FeatureItem& item, std::string name) const;

  const planner::Task& task_;
  FeatureTemplates templates_;
  planner::Goal public_goal_;
  std::unordered_set<std::string> goal_objects_;
  std::shared_ptr<planner::RelaxedExploration> exploration_;
  std::int64_t last_distance_ = -1;  // h_FF of the state before the step being featurized
  std::shared_ptr<planner::ExactGoalDistance> exact_;
  std::vector<std::int32_t> schema_of_;     // per operator, index into schema_names_
  std::vector<std::string> schema_names_;
  std::vector<char> schema_is_mover_;
  std::vector<char> mover_adds_;            // per fact: some mover operator adds it
  std::vector<std::vector<planner::OperatorId>> achievers_;  // per fact
};

// "(navigate l0 l1)" -> "navigate"
std::string_view action_name_of(std::string_view ground_action);

}  // namespace explica::stages
