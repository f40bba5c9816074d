// Causal links by last achiever and the goal atoms each step serves (planner/causal_links.hpp),
// on gripper, whose links a person can check by hand.
#include "planner/causal_links.hpp"

#include <gtest/gtest.h>

#include "planner/validator.hpp"
#include "planner_test_support.hpp"

namespace explica::planner {
namespace {

std::vector<OperatorId> resolve(const Task& task, const std::vector<std::string>& steps) {
  // Every step applies; the task's own goal (all four balls) need not be reached.
  const PlanValidation v = validate_plan(task, steps);
  EXPECT_FALSE(v.failing_step) << v.reason;
  return v.operators;
}

FactId fact(const Task& task, const std::string& atom) {
  const auto f = task.find_fact(atom);
  EXPECT_TRUE(f) << atom;
  return f.value_or(0);
}

TEST(CausalLinks, GripperChainsReachTheGoalAtomTheyServe) {
  const Task task = testing::load_ipc("gripper", "prob01.pddl");  // 4 balls rooma -> roomb
  // A detour (move to roomb and back) that serves nothing, then ball1 carried over.
  const std::vector<std::string> steps = {
      "(move rooma roomb)", "(move roomb rooma)", "(pick ball1 rooma left)", "(move rooma roomb)",
      "(drop ball1 roomb left)"};
  const auto plan = resolve(task, {steps.begin(), steps.end()});
  const Goal goal = task.make_goal({"(at ball1 roomb)"});
  const CausalStructure cs = causal_structure(task, plan, goal);

  // (pick ball1 rooma left) needs (at-robby rooma) from step 1, the rest from the initial state.
  bool from_step1 = false;
  for (std::size_t index : cs.needs[2]) {
    const CausalLink& l = cs.links[index];
    if (l.fact == fact(task, "(at-robby rooma)")) from_step1 = l.producer == 1;
    if (l.fact == fact(task, "(at ball1 rooma)") || l.fact == fact(task, "(free left)")) {
      EXPECT_EQ(l.producer, CausalLink::kInitialState);
    }
  }
  EXPECT_TRUE(from_step1);

  const FactId g = fact(task, "(at ball1 roomb)");
  ASSERT_EQ(cs.goals[4].size(), 1u);  // the drop achieves it
  EXPECT_EQ(cs.goals[4][0].goal, g);
  EXPECT_EQ(cs.goals[4][0].distance, 1u);
  ASSERT_EQ(cs.goals[2].size(), 1u);  // pick -> (carry ball1 left) -> drop -> goal
  EXPECT_EQ(cs.goals[2][0].distance, 2u);
  EXPECT_EQ(cs.goals[2][0].via, 4u);
  // Step 0 goes to roomb, but step 1's (at-robby rooma) is what pick uses; step 0 only enables
  // step 1: it is on a chain (0 -> 1 -> 2 -> 4), at distance 4.  The detour is explained, far away.
  ASSERT_EQ(cs.goals[0].size(), 1u);
  EXPECT_EQ(cs.goals[0][0].distance, 4u);
  EXPECT_TRUE(cs.goals_from_initial_state.empty());
}

TEST(CausalLinks, StepsThatFeedNoGoalSupportNothing) {
  const Task task = testing::load_ipc("gripper", "prob01.pddl");
  // ball2 is picked and dropped back where it was: it serves the public goal (ball1 only) not at all.
  const auto plan = resolve(task, {"(pick ball2 rooma right)", "(drop ball2 rooma right)", "(pick ball1 rooma left)",
                                   "(move rooma roomb)", "(drop ball1 roomb left)"});
  const Goal goal = task.make_goal({"(at ball1 roomb)", "(at ball3 rooma)"});
  const CausalStructure cs = causal_structure(task, plan, goal);
  EXPECT_TRUE(cs.goals[0].empty());
  EXPECT_TRUE(cs.goals[1].empty());  // (free right) and (at ball2 rooma) are needed by no one later
  EXPECT_EQ(cs.goals[2].size(), 1u);
  ASSERT_EQ(cs.goals_from_initial_state.size(), 1u);  // ball3 was there all along
  EXPECT_EQ(cs.goals_from_initial_state[0], fact(task, "(at ball3 rooma)"));
  // Every goal atom has exactly one goal link.
  std::size_t goal_links = 0;
  for (const CausalLink& l : cs.links) goal_links += l.consumer == CausalLink::kGoal;
  EXPECT_EQ(goal_links, 2u);
}

}  // namespace
}  // namespace explica::planner
