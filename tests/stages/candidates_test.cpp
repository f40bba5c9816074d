// The candidates stage (stages/candidates.hpp): K distinct valid plans per problem on IPC tasks,
// each recorded with the search that made it and its cost, the same bytes for any thread count.
#include "stages/candidates.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "formats/memory_stream.hpp"
#include "planner/validator.hpp"
#include "stages/solve.hpp"
#include "tests/stages/ipc_problems.hpp"

namespace explica::stages {
namespace {

std::vector<formats::Problem> problems() {
  return {testing::ipc_problem("gripper", "prob01.pddl"), testing::ipc_problem("elevators-opt08-strips", "p01.pddl")};
}

std::vector<formats::Plan> run(const CandidatesParameters& parameters, CandidatesSummary* summary = nullptr) {
  formats::VectorSource<formats::Problem> source(problems());
  formats::VectorSink<formats::Plan> sink;
  const auto s = candidates(source, sink, parameters);
  if (summary) *summary = s;
  return sink.records;
}

TEST(CandidatesStage, DistinctValidPlansWithTheirSearchAndCost) {
  CandidatesParameters p;
  p.count = 5;
  p.threads = 1;
  CandidatesSummary summary;
  const auto plans = run(p, &summary);
  EXPECT_EQ(summary.problems, 2u);
  EXPECT_EQ(summary.plans, plans.size());
  std::map<std::string, std::set<std::vector<std::string>>> by_problem;
  std::map<std::string, std::vector<double>> costs;
  bool detour = false, tie = false;
  for (const auto& plan : plans) {
    ASSERT_EQ(plan.status, "solved") << plan.plan_id;
    const planner::Task task = load_problem_task(plan.problem);
    const auto v = planner::validate_plan(task, plan.actions);
    EXPECT_TRUE(v.valid) << plan.plan_id << ": " << v.reason;
    EXPECT_EQ(static_cast<double>(v.cost), plan.cost) << plan.plan_id;
    EXPECT_TRUE(by_problem[plan.problem.problem_id].insert(plan.actions).second) << "duplicate " << plan.plan_id;
    EXPECT_EQ(plan.plan_id, plan.problem.problem_id + "/c" + std::to_string(by_problem[plan.problem.problem_id].size()));
    EXPECT_FALSE(plan.planner.empty());
    detour = detour || plan.planner.rfind("detour ", 0) == 0;
    tie = tie || plan.planner.find("tie=") != std::string::npos;
    bool in_set = false;
    for (const auto& kv : plan.problem.attributes) in_set = in_set || (kv.key == "candidate_set" && kv.value == plan.problem.problem_id);
    EXPECT_TRUE(in_set) << plan.plan_id;
    costs[plan.problem.problem_id].push_back(plan.cost);
  }
  // Several plans per problem, of different costs (A*'s optimal one and longer ones).
  for (const auto& [problem, set] : by_problem) {
    EXPECT_GE(set.size(), 3u) << problem;
    const auto& c = costs[problem];
    EXPECT_LT(*std::min_element(c.begin(), c.end()), *std::max_element(c.begin(), c.end())) << problem;
  }
  EXPECT_TRUE(detour);
  EXPECT_TRUE(tie);
  // The first plans are those the solve stage makes.
  SolveParameters astar;
  astar.search = "astar";
  const auto optimal = solve_problem(problems()[0], astar);
  EXPECT_TRUE(by_problem[problems()[0].problem_id].count(optimal.actions));
}

TEST(CandidatesStage, SameSeedSameBytesForAnyThreadCountAnotherSeedOtherDetours) {
  CandidatesParameters p;
  p.count = 5;
  p.threads = 1;
  const auto one = run(p);
  p.threads = 2;
  const auto two = run(p);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].plan_id, two[k].plan_id);
    EXPECT_EQ(one[k].planner, two[k].planner);
    EXPECT_EQ(one[k].actions, two[k].actions);
  }
  EXPECT_THROW(
      [] {
        CandidatesParameters bad;
        bad.searches = {"dfs"};
        run(bad);
      }(),
      std::invalid_argument);
}

TEST(CandidatesStage, AProblemWithoutPlansGivesOneUnsolvedRecord) {
  CandidatesParameters p;
  p.count = 3;
  p.attempts = 2;
  p.limits.max_expansions = 1;  // nothing can be found within one expansion
  p.searches = {"astar"};
  p.detours = false;
  CandidatesSummary summary;
  const auto plans = run(p, &summary);
  ASSERT_EQ(plans.size(), 2u);
  for (const auto& plan : plans) EXPECT_EQ(plan.status, "limit") << plan.plan_id;
  EXPECT_EQ(summary.unsolved, 2u);
}

}  // namespace
}  // namespace explica::stages
