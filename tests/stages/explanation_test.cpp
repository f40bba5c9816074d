// The explanation of a plan (stages/explanation.hpp) on a gripper plan whose causal links a person
// can check by hand: who needs what from whom, which goal atoms each action serves, and the
// detour at the end that serves nothing, reported as the action a watcher cannot explain.
#include "stages/explanation.hpp"

#include <gtest/gtest.h>

#include <map>

#include "planner/validator.hpp"
#include "tests/planner/planner_test_support.hpp"

namespace explica::stages {
namespace {

// prob01: four balls from rooma to roomb, two grippers; the last move goes back for nothing.
const std::vector<std::string> kPlan = {
    "(pick ball1 rooma left)", "(pick ball2 rooma right)", "(move rooma roomb)",  "(drop ball1 roomb left)",
    "(drop ball2 roomb right)", "(move roomb rooma)",      "(pick ball3 rooma left)", "(pick ball4 rooma right)",
    "(move rooma roomb)",      "(drop ball3 roomb left)",  "(drop ball4 roomb right)", "(move roomb rooma)"};

std::map<std::string, std::size_t> needs_of(const ActionExplanation& a) {
  std::map<std::string, std::size_t> m;
  for (const auto& n : a.needs) m[n.fact] = n.from;
  return m;
}

std::map<std::string, std::size_t> supports_of(const ActionExplanation& a) {
  std::map<std::string, std::size_t> m;
  for (const auto& s : a.supports) m[s.fact + " -> " + std::to_string(s.to)] = s.to;
  return m;
}

class GripperExplanation : public ::testing::Test {
 protected:
  planner::Task task = planner::testing::load_ipc("gripper", "prob01.pddl");
  std::vector<planner::OperatorId> plan() const {
    const planner::PlanValidation v = planner::validate_plan(task, kPlan);
    EXPECT_TRUE(v.valid) << v.reason;
    return v.operators;
  }
};

TEST_F(GripperExplanation, CausalLinksAreTheHandCheckedOnes) {
  const PlanExplanation e = explain_plan(task, plan(), public_goal_atoms(task, {}), nullptr);
  ASSERT_EQ(e.actions.size(), kPlan.size());
  EXPECT_EQ(e.steps, 12u);
  EXPECT_EQ(e.cost, 12);
  EXPECT_FALSE(e.has_model);
  // 1 (pick ball1 rooma left): everything from the initial state; its carry feeds the drop (4).
  EXPECT_EQ(needs_of(e.actions[0]),
            (std::map<std::string, std::size_t>{{"(at ball1 rooma)", 0}, {"(at-robby rooma)", 0}, {"(free left)", 0}}));
  EXPECT_EQ(supports_of(e.actions[0]), (std::map<std::string, std::size_t>{{"(carry ball1 left) -> 4", 4}}));
  // It serves ball1's goal atom through the drop (2 links), and ball3's too: the drop frees the
  // left gripper the pick of ball3 (7) uses, whose drop (10) achieves it (4 links).
  std::map<std::string, std::pair<std::size_t, std::size_t>> served;
  for (const auto& s : e.actions[0].serves_goals) served[s.goal] = {s.distance, s.via};
  EXPECT_EQ(served, (std::map<std::string, std::pair<std::size_t, std::size_t>>{{"(at ball1 roomb)", {2, 4}},
                                                                               {"(at ball3 roomb)", {4, 10}}}));
  // 4 (drop ball1 roomb left): the pick's carry, the move's place; achieves its goal atom and
  // frees the left gripper for the pick of ball3 (7).
  EXPECT_EQ(needs_of(e.actions[3]),
            (std::map<std::string, std::size_t>{{"(at-robby roomb)", 3}, {"(carry ball1 left)", 1}}));
  EXPECT_EQ(e.actions[3].achieves_goal, std::vector<std::string>{"(at ball1 roomb)"});
  EXPECT_EQ(supports_of(e.actions[3]), (std::map<std::string, std::size_t>{{"(free left) -> 7", 7}}));
  // 7 (pick ball3 rooma left): the ball from the start, the room from the move back (6), the
  // gripper from the drop (4).
  EXPECT_EQ(needs_of(e.actions[6]),
            (std::map<std::string, std::size_t>{{"(at ball3 rooma)", 0}, {"(at-robby rooma)", 6}, {"(free left)", 4}}));
  // The first move serves all four goals through the chain (move back, picks, move, drops).
  EXPECT_EQ(e.actions[2].serves_goals.size(), 4u);
  // 12, the detour: supports nothing, serves no goal, the one inexplicable action.
  EXPECT_TRUE(e.actions[11].supports.empty());
  EXPECT_TRUE(e.actions[11].achieves_goal.empty());
  EXPECT_TRUE(e.actions[11].serves_goals.empty());
  EXPECT_TRUE(e.actions[11].inexplicable);
  EXPECT_EQ(e.actions[11].why, std::vector<std::string>{"supports no goal atom of G"});
  EXPECT_EQ(e.most_likely_inexplicable, std::vector<std::size_t>{12});
  for (std::size_t i = 0; i + 1 < e.actions.size(); ++i) EXPECT_FALSE(e.actions[i].inexplicable) << kPlan[i];
}

TEST_F(GripperExplanation, APublicGoalSubsetLeavesTheOtherBallsUnexplained) {
  const auto goal = public_goal_atoms(task, {"(AT ball1  roomb)"});
  EXPECT_EQ(goal, std::vector<std::string>{"(at ball1 roomb)"});
  const PlanExplanation e = explain_plan(task, plan(), goal, nullptr);
  // Carrying ball2 serves nothing the watcher knows of; the pick of ball1 still does.
  EXPECT_TRUE(e.actions[1].inexplicable);
  EXPECT_FALSE(e.actions[0].inexplicable);
  EXPECT_TRUE(e.actions[4].inexplicable);  // (drop ball2 roomb right)
  EXPECT_THROW(public_goal_atoms(task, {"(at ball9 roomb)"}), std::invalid_argument);
  EXPECT_THROW(public_goal_atoms(task, {"(at ball1 rooma)"}), std::invalid_argument);  // a fact, not a goal
}

TEST_F(GripperExplanation, JsonHasOneEntryPerActionWithTheDocumentedFields) {
  const formats::Json j = explanation_json(explain_plan(task, plan(), public_goal_atoms(task, {}), nullptr));
  ASSERT_EQ(j.at("actions").size(), kPlan.size());
  EXPECT_TRUE(j.at("model").is_null());
  EXPECT_EQ(j.at("public_goal").size(), 4u);
  for (std::size_t i = 0; i < kPlan.size(); ++i) {
    const formats::Json& a = j.at("actions").at(i);
    EXPECT_EQ(a.at("step"), i + 1);
    EXPECT_EQ(a.at("action"), kPlan[i]);
    for (const char* field : {"needs", "supports", "achieves_goal", "serves_goals", "serves_no_goal", "inexplicable", "why"})
      EXPECT_TRUE(a.contains(field)) << field;
    EXPECT_FALSE(a.contains("labels"));  // no model
  }
  EXPECT_EQ(j.at("most_likely_inexplicable"), formats::Json({12}));
  const std::string text = explanation_text(explain_plan(task, plan(), public_goal_atoms(task, {}), nullptr));
  EXPECT_NE(text.find("\n12  (move roomb rooma)\n    needs     (at-robby roomb) from 9\n    supports  nothing\n"
                      "    serves    no goal atom of G\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("supports no goal atom of G"), std::string::npos) << text;
}

}  // namespace
}  // namespace explica::stages
