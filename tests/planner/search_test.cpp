// The search configurations on small IPC tasks: plans validate, A* is optimal, runs are
// deterministic, limits stop a search, and the evaluator hook carries per-node data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/heuristics/lm_cut.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "planner_test_support.hpp"

namespace explica::planner {
namespace {

using testing::load_ipc;

struct TaskCase {
  std::string dir, file;
  std::int64_t optimal_cost;  // from anchors/README.md (A* LM-cut)
};

const std::vector<TaskCase> kSmallTasks = {
    {"blocks", "probBLOCKS-4-0.pddl", 6},        {"blocks", "probBLOCKS-5-0.pddl", 12},
    {"blocks", "probBLOCKS-6-0.pddl", 12},       {"blocks", "probBLOCKS-7-0.pddl", 20},
    {"blocks", "probBLOCKS-8-0.pddl", 18},       {"rovers", "p01.pddl", 10},
    {"rovers", "p02.pddl", 8},                   {"rovers", "p03.pddl", 11},
    {"rovers", "p04.pddl", 8},                   {"gripper", "prob01.pddl", 11},
    {"gripper", "prob02.pddl", 17},              {"elevators-opt08-strips", "p01.pddl", 42},
    {"elevators-opt08-strips", "p02.pddl", 26},  {"tiny-negprec", "p01.pddl", 3},
};

class SmallTasks : public ::testing::TestWithParam<TaskCase> {};

TEST_P(SmallTasks, EverySearchFindsAValidPlan) {
  Task task = load_ipc(GetParam().dir, GetParam().file);
  for (std::string search : {"ff", "gbfs"}) {
    PlannerConfig config;
    config.search = search;
    SearchResult r = solve_task(task, config);
    ASSERT_EQ(r.status, SearchStatus::solved) << search;
    PlanValidation v = validate_plan(task, operator_names(task, r.plan));
    EXPECT_TRUE(v.valid) << search << ": " << v.reason;
    EXPECT_EQ(v.cost, r.cost);
    EXPECT_GE(r.cost, GetParam().optimal_cost);
  }
}

TEST_P(SmallTasks, AstarLmCutFindsTheOptimalCost) {
  if (testing::sanitize_build() && GetParam().optimal_cost > 20) GTEST_SKIP() << "heavy under sanitizers";
  Task task = load_ipc(GetParam().dir, GetParam().file);
  PlannerConfig config;
  config.search = "astar";
  SearchResult r = solve_task(task, config);
  ASSERT_EQ(r.status, SearchStatus::solved);
  EXPECT_EQ(r.cost, GetParam().optimal_cost);
  EXPECT_LE(r.initial_h, GetParam().optimal_cost);
  EXPECT_TRUE(validate_plan(task, operator_names(task, r.plan)).valid);
}

INSTANTIATE_TEST_SUITE_P(Ipc, SmallTasks, ::testing::ValuesIn(kSmallTasks), [](const auto& case_info) {
  std::string n = case_info.param.dir + "_" + case_info.param.file;
  for (auto& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
});

TEST(Search, SameConfigurationGivesTheSamePlan) {
  Task task = load_ipc("rovers", "p03.pddl");
  for (std::string search : {"ff", "gbfs", "astar"}) {
    PlannerConfig config;
    config.search = search;
    SearchResult a = solve_task(task, config), b = solve_task(task, config);
    EXPECT_EQ(a.plan, b.plan) << search;
    EXPECT_EQ(a.counters.expansions, b.counters.expansions) << search;
  }
}

TEST(Search, ExpansionLimitStopsDeterministically) {
  Task task = load_ipc("blocks", "probBLOCKS-7-0.pddl");
  PlannerConfig config;
  config.search = "astar";
  config.limits.max_expansions = 10;
  SearchResult r = solve_task(task, config);
  EXPECT_EQ(r.status, SearchStatus::limit);
  EXPECT_EQ(r.limit_reached, "expansions");
  EXPECT_EQ(r.counters.expansions, 10u);
  config.limits = {};
  config.limits.max_evaluations = 5;
  config.search = "gbfs";
  r = solve_task(task, config);
  EXPECT_EQ(r.status, SearchStatus::limit);
  EXPECT_EQ(r.limit_reached, "evaluations");
}

TEST(Search, UnsolvableTaskIsReported) {
  Task task = load_task("(define (domain d) (:predicates (p) (q) (r)) (:action a :parameters () :precondition (p) :effect (and (q) (not (p)))))"
                        "",
                        "d.pddl", "(define (problem x) (:domain d) (:init (p)) (:goal (and (q) (p))))", "p.pddl");
  for (std::string search : {"ff", "gbfs", "astar"}) {
    PlannerConfig config;
    config.search = search;
    EXPECT_EQ(solve_task(task, config).status, SearchStatus::unsolvable) << search;
  }
}

// An evaluator that counts depth through per-node data and checks it against the path length.
struct DepthData : NodeData {
  std::size_t depth = 0;
};

class CheckingEvaluator : public Evaluator {
 public:
  explicit CheckingEvaluator(const Task& t) : ff_(t) {}
  void evaluate(const EvaluationContext& c, Evaluation& out) override {
    ff_.evaluate(c, out);
    auto data = std::make_shared<DepthData>();
    const auto* parent = static_cast<const DepthData*>(c.parent_data);
    data->depth = parent ? parent->depth + 1 : 0;
    if (data->depth != c.depth || c.prefix().size() != c.depth) ++mismatches;
    if (!c.prefix().empty() && c.prefix().back() != c.via) ++mismatches;
    out.data = std::move(data);
    ++calls;
  }
  bool provides_preferred() const override { return true; }
  std::string name() const override { return "checking"; }
  int calls = 0, mismatches = 0;

 private:
  FfEvaluator ff_;
};

TEST(EvaluatorHook, NodeDataAndPrefixReachChildrenInEverySearch) {
  Task task = load_ipc("blocks", "probBLOCKS-6-0.pddl");
  CheckingEvaluator e1(task), e2(task), e3(task);
  EXPECT_EQ(enforced_hill_climbing(task, e1).status, SearchStatus::solved);
  EXPECT_EQ(greedy_best_first(task, e2).status, SearchStatus::solved);
  EXPECT_EQ(astar(task, e3).status, SearchStatus::solved);
  for (auto* e : {&e1, &e2, &e3}) {
    EXPECT_GT(e->calls, 1);
    EXPECT_EQ(e->mismatches, 0);
  }
}

TEST(Heuristics, OrderingAndAlternativeGoal) {
  Task task = load_ipc("blocks", "probBLOCKS-5-0.pddl");
  RelaxedExploration rx(task);
  LmCut lmcut(task);
  State s = task.initial_state();
  std::int64_t hmax = rx.h_max(s), hadd = rx.h_add(s), lm = lmcut.value(s);
  RelaxedPlan plan;
  std::int64_t hff = rx.h_ff(s, nullptr, &plan);
  EXPECT_LE(hmax, lm);
  EXPECT_LE(lm, 12);  // optimal cost
  EXPECT_LE(hff, hadd);
  EXPECT_EQ(hff, static_cast<std::int64_t>(plan.operators.size()));
  // The relaxed plan is executable in the relaxation, in its order, and reaches the goal.
  State relaxed = s;
  for (OperatorId o : plan.operators) {
    for (FactId f : task.op(o).pre) ASSERT_TRUE(relaxed.test(f)) << task.op(o).name;
    for (FactId f : task.op(o).add) relaxed.set(f);
  }
  for (FactId g : task.goal().facts) EXPECT_TRUE(relaxed.test(g));
  ASSERT_FALSE(plan.helpful.empty());
  for (OperatorId o : plan.helpful) EXPECT_TRUE(task.applicable(o, s));
  // A goal already true costs nothing; an impossible goal is a dead end.
  Goal now = task.make_goal(task.atoms(s));
  EXPECT_EQ(rx.h_ff(s, &now, nullptr), 0);
  EXPECT_EQ(lmcut.value(s, &now), 0);
  Goal impossible = task.make_goal({"(on a a a)"});
  EXPECT_TRUE(impossible.impossible);
  EXPECT_GE(rx.h_add(s, &impossible), kInfiniteCost);
}

}  // namespace
}  // namespace explica::planner
