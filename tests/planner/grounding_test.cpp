// Grounding on the IPC tasks: static facts compiled away, costs, negative preconditions, lookups.
#include <gtest/gtest.h>

#include <algorithm>

#include "planner_test_support.hpp"
#include "planner/successor_generator.hpp"
#include "planner/validator.hpp"

namespace explica::planner {
namespace {

using testing::load_ipc;

TEST(Grounding, RoversStaticFactsAreCompiledAwayButQueryable) {
  Task t = load_ipc("rovers", "p01.pddl");
  EXPECT_TRUE(t.is_static_fact("(can_traverse rover0 waypoint3 waypoint0)"));
  EXPECT_FALSE(t.find_fact("(can_traverse rover0 waypoint3 waypoint0)").has_value());
  ASSERT_TRUE(t.find_fact("(AT Rover0 Waypoint3)").has_value());
  EXPECT_TRUE(t.initial_state().test(*t.find_fact("(at rover0 waypoint3)")));
  auto atoms = t.atoms(t.initial_state(), true);
  EXPECT_NE(std::find(atoms.begin(), atoms.end(), "(visible waypoint1 waypoint0)"), atoms.end());
  for (const auto& op : t.operators())
    for (FactId f : op.pre) EXPECT_LT(static_cast<std::size_t>(f), t.num_facts());
}

TEST(Grounding, ElevatorsCostsComeFromStaticCostFunctions) {
  Task t = load_ipc("elevators-opt08-strips", "p01.pddl");
  EXPECT_FALSE(t.unit_cost());
  auto op = t.find_operator("(move-up-slow slow0-0 n2 n3)");
  ASSERT_TRUE(op.has_value());
  EXPECT_EQ(t.op(*op).cost, 6);  // (= (travel-slow n2 n3) 6)
  auto board = t.find_operator("(board p0 fast0 n0 n0 n1)");
  ASSERT_TRUE(board.has_value());
  EXPECT_EQ(t.op(*board).cost, 0);  // no increase: cost 0 under the metric
}

TEST(Grounding, NegativePreconditionsAreKept) {
  Task t = load_ipc("tiny-negprec", "p01.pddl");
  State s = t.initial_state();
  auto move = t.find_operator("(move r2 r3)");
  ASSERT_TRUE(move.has_value());
  EXPECT_FALSE(t.op(*move).pre_neg.empty());
  auto steps = std::vector<std::string>{"(move r1 r2)", "(move r2 r3)"};
  PlanValidation v = validate_plan(t, steps);
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.failing_step, 1u);
  EXPECT_EQ(v.failed_precondition, "precondition (not (locked r2 r3)) does not hold");
  v = validate_plan(t, {"(move r1 r2)", "(unlock r2 r3)", "(move r2 r3)"});
  EXPECT_TRUE(v.valid) << v.reason;
}

TEST(Grounding, SuccessorGeneratorMatchesBruteForce) {
  for (auto [dir, file] : {std::pair{"blocks", "probBLOCKS-6-0.pddl"}, {"rovers", "p03.pddl"}, {"gripper", "prob02.pddl"}}) {
    Task t = load_ipc(dir, file);
    SuccessorGenerator gen(t);
    State s = t.initial_state();
    std::vector<OperatorId> ops;
    for (int step = 0; step < 6; ++step) {
      gen.applicable(s, ops);
      std::vector<OperatorId> brute;
      for (OperatorId o = 0; o < static_cast<OperatorId>(t.num_operators()); ++o)
        if (t.applicable(o, s)) brute.push_back(o);
      ASSERT_EQ(ops, brute) << dir;
      ASSERT_FALSE(ops.empty());
      s = t.successor(ops[static_cast<std::size_t>(step) % ops.size()], s);
    }
  }
}

TEST(Grounding, UnreachableGoalIsFlagged) {
  Task t = load_task("(define (domain d) (:predicates (p) (q)) (:action a :parameters () :precondition (p) :effect (not (p))))", "d.pddl",
                     "(define (problem x) (:domain d) (:init (p)) (:goal (q)))", "p.pddl");
  EXPECT_TRUE(t.goal().impossible);
  EXPECT_EQ(t.goal().impossible_atoms, std::vector<std::string>{"(q)"});
}

}  // namespace
}  // namespace explica::planner
