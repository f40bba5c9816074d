// The solve stage: order, ids, statuses, statistics, reproducibility across thread counts.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "formats/memory_stream.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/solve.hpp"
#include "tests/stages/ipc_problems.hpp"

namespace explica::stages {
namespace {

using testing::read_ipc;

std::vector<formats::Problem> problems() {
  std::vector<formats::Problem> out;
  for (auto [dir, file] : {std::pair{"rovers", "p01.pddl"}, {"blocks", "probBLOCKS-5-0.pddl"}, {"gripper", "prob01.pddl"},
                           {"rovers", "p03.pddl"}, {"blocks", "probBLOCKS-4-0.pddl"}, {"tiny-negprec", "p01.pddl"}}) {
    formats::Problem p = testing::ipc_problem(dir, file);
    p.group_id.clear();
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<formats::Plan> run(const SolveParameters& params) {
  formats::VectorSource<formats::Problem> source(problems());
  formats::VectorSink<formats::Plan> sink;
  solve(source, sink, params);
  EXPECT_TRUE(sink.closed);
  return sink.records;
}

TEST(SolveStage, PlansComeInInputOrderAndValidate) {
  SolveParameters params;
  params.search = "astar";
  params.threads = 2;
  auto plans = run(params);
  auto input = problems();
  ASSERT_EQ(plans.size(), input.size());
  for (std::size_t i = 0; i < plans.size(); ++i) {
    EXPECT_EQ(plans[i].plan_id, input[i].problem_id + "/astar-lmcut");
    EXPECT_EQ(plans[i].planner, "astar-lmcut");
    EXPECT_EQ(plans[i].status, "solved");
    EXPECT_GT(plans[i].statistics.evaluations, 0u);
    EXPECT_EQ(plans[i].statistics.wall_seconds, 0.0);
    planner::Task task = planner::load_task(input[i].domain_pddl, "d", input[i].problem_pddl, "p");
    auto v = planner::validate_plan(task, plans[i].actions);
    EXPECT_TRUE(v.valid) << v.reason;
    EXPECT_EQ(v.cost, plans[i].cost);
  }
  EXPECT_EQ(plans[0].cost, 10);  // rovers p01, optimal
  EXPECT_EQ(plans[1].cost, 12);  // blocks 5-0, optimal
}

TEST(SolveStage, OutputDoesNotDependOnThreadCount) {
  SolveParameters one, many;
  one.threads = 1;
  many.threads = 3;
  auto a = run(one), b = run(many);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].actions, b[i].actions);
    EXPECT_EQ(a[i].statistics.expansions, b[i].statistics.expansions);
  }
}

TEST(SolveStage, LimitsAndBadInput) {
  SolveParameters params;
  params.search = "astar";
  params.limits.max_expansions = 1;
  for (const auto& p : run(params))
    if (p.actions.size() > 1) {
      EXPECT_EQ(p.status, "limit") << p.plan_id;
    }
  formats::Problem broken = problems()[0];
  broken.problem_pddl = "(define (problem x) (:domain rover) (:init (nonsense)) (:goal (nonsense)))";
  formats::VectorSource<formats::Problem> source({broken});
  formats::VectorSink<formats::Plan> sink;
  EXPECT_THROW(solve(source, sink, SolveParameters{}), std::runtime_error);
  params.search = "dfs";
  EXPECT_THROW(run(params), std::invalid_argument);
}

}  // namespace
}  // namespace explica::stages
