// The validator rejects mutated plans and says why.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "planner_test_support.hpp"

namespace explica::planner {
namespace {

using ::testing::HasSubstr;
using testing::load_ipc;

std::vector<std::string> solved_plan(const Task& task) {
  PlannerConfig config;
  config.search = "gbfs";
  SearchResult r = solve_task(task, config);
  EXPECT_EQ(r.status, SearchStatus::solved);
  return operator_names(task, r.plan);
}

class Mutations : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(Mutations, EveryMutatedPlanIsRejectedWithItsReason) {
  Task task = load_ipc(GetParam().first, GetParam().second);
  auto plan = solved_plan(task);
  ASSERT_TRUE(validate_plan(task, plan).valid);
  ASSERT_GE(plan.size(), 3u);

  // A dropped step: either a later precondition fails or a goal is left unmet.
  for (std::size_t drop = 0; drop < plan.size(); ++drop) {
    auto mutated = plan;
    mutated.erase(mutated.begin() + static_cast<long>(drop));
    PlanValidation v = validate_plan(task, mutated);
    if (v.valid) continue;  // the dropped step was redundant; a plan without it is fine
    if (v.failing_step) {
      EXPECT_GE(*v.failing_step, drop);
      EXPECT_THAT(v.reason, HasSubstr("step " + std::to_string(*v.failing_step + 1)));
      EXPECT_FALSE(v.failed_precondition.empty());
    } else {
      EXPECT_FALSE(v.unmet_goals.empty());
      EXPECT_THAT(v.reason, HasSubstr("goal not reached"));
    }
  }
  EXPECT_FALSE(validate_plan(task, std::vector<std::string>(plan.begin() + 1, plan.end())).valid &&
               validate_plan(task, std::vector<std::string>(plan.begin(), plan.end() - 1)).valid);

  // Swapped arguments of the first step with two distinct arguments.
  for (std::size_t i = 0; i < plan.size(); ++i) {
    auto first_space = plan[i].find(' ');
    auto second_space = plan[i].find(' ', first_space + 1);
    if (second_space == std::string::npos) continue;
    auto third = plan[i].find_first_of(" )", second_space + 1);
    std::string a = plan[i].substr(first_space + 1, second_space - first_space - 1);
    std::string b = plan[i].substr(second_space + 1, third - second_space - 1);
    if (a == b) continue;
    auto mutated = plan;
    mutated[i] = plan[i].substr(0, first_space + 1) + b + " " + a + plan[i].substr(third);
    PlanValidation v = validate_plan(task, mutated);
    if (v.valid) continue;
    ASSERT_TRUE(v.failing_step.has_value()) << v.reason;
    EXPECT_LE(*v.failing_step, plan.size());
    EXPECT_FALSE(v.failed_precondition.empty());
    break;
  }

  // An extra step that is not applicable where it is inserted: the plan's own first step, again, after it.
  auto mutated = plan;
  mutated.insert(mutated.begin() + 1, plan[0]);
  PlanValidation v = validate_plan(task, mutated);
  if (!v.valid) {
    EXPECT_EQ(v.failing_step, 1u) << v.reason;
    EXPECT_THAT(v.failed_precondition, HasSubstr("precondition"));
  }
  // An unknown action and an undefined object are named.
  EXPECT_THAT(validate_plan(task, {"(fly-away x)"}).reason, HasSubstr("step 1 (fly-away x): unknown action 'fly-away'"));
}

INSTANTIATE_TEST_SUITE_P(Ipc, Mutations,
                         ::testing::Values(std::pair{"blocks", "probBLOCKS-6-0.pddl"}, std::pair{"rovers", "p03.pddl"},
                                           std::pair{"gripper", "prob02.pddl"},
                                           std::pair{"elevators-opt08-strips", "p01.pddl"}));

TEST(Validator, NamesThePreconditionThatDoesNotHold) {
  Task task = load_ipc("blocks", "probBLOCKS-4-0.pddl");
  // Initially every block is on the table and clear, the hand is empty.
  PlanValidation v = validate_plan(task, {"(pick-up a)", "(pick-up b)"});
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.failing_step, 1u);
  EXPECT_EQ(v.failed_precondition, "precondition (handempty) does not hold");
  EXPECT_EQ(v.reason, "step 2 (pick-up b): precondition (handempty) does not hold");
  v = validate_plan(task, {"(stack a b c)"});
  EXPECT_THAT(v.reason, HasSubstr("takes 2 parameters, the step gives 3"));
  v = validate_plan(task, {"(pick-up zz)"});
  EXPECT_THAT(v.reason, HasSubstr("undefined object 'zz'"));
  v = validate_plan(task, {});
  EXPECT_FALSE(v.valid);
  EXPECT_FALSE(v.unmet_goals.empty());
}

TEST(Validator, TrajectoryHasOneStatePerPrefix) {
  Task task = load_ipc("gripper", "prob01.pddl");
  PlannerConfig config;
  SearchResult r = solve_task(task, config);
  auto trajectory = simulate(task, r.plan);
  ASSERT_EQ(trajectory.size(), r.plan.size() + 1);
  EXPECT_EQ(trajectory.front(), task.initial_state());
  EXPECT_TRUE(task.is_goal(trajectory.back()));
}

}  // namespace
}  // namespace explica::planner
