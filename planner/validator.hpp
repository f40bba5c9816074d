#pragma once
// Plan simulation and validation, VAL's job: apply each step in turn and, on failure, name the
// first failing step and the precondition that does not hold, or the goal atoms left unmet.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "planner/task.hpp"

namespace explica::planner {

struct PlanValidation {
  bool valid = false;
  std::optional<std::size_t> failing_step;  // 0-based index of the first step that cannot be applied
  std::string failing_action;               // that step as written
  std::string failed_precondition;          // "(clear b)", "(not (visited r2))", or why the step is malformed
  std::vector<std::string> unmet_goals;     // goal literals false after the last step (when all steps applied)
  std::vector<OperatorId> operators;        // the steps resolved to operators, up to the failure
  std::int64_t cost = 0;                    // cost of the applied steps
  // One line: "step 3 (stack a b): precondition (clear b) does not hold" / "goal not reached: (on a b)" / "valid".
  std::string reason;
};

// Validates a plan given as printed steps "(action args...)" (case-insensitive).
PlanValidation validate_plan(const Task& task, const std::vector<std::string>& steps);

// Why `step` cannot be applied in `s`: the first precondition of its action schema (in source order)
// that is false, or what is wrong with the step (unknown action, arity, undefined object, type).
// Empty when the step is applicable.
std::string explain_inapplicable(const Task& task, const std::string& step, const State& s);

// The state trajectory s_0 .. s_N of a plan of operator ids; throws std::invalid_argument when a
// step is not applicable (use validate_plan to learn why).
std::vector<State> simulate(const Task& task, const std::vector<OperatorId>& plan);
std::vector<std::string> operator_names(const Task& task, const std::vector<OperatorId>& plan);
std::int64_t plan_cost(const Task& task, const std::vector<OperatorId>& plan);

}  // namespace explica::planner
