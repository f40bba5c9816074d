// FF 2.3's techniques in `--search ff`: the goal agenda (Koehler & Hoffmann's reasonable
// orderings), added-goal deletion and cutting loops out of the plan.  What a user sees: FF's
// agenda on blocks (towers built bottom-up), plans on blocks 4-0 … 14-0 no longer than FF 2.3's,
// each technique switchable and the plans valid and deterministic either way.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "planner/planner.hpp"
#include "planner/search/goal_agenda.hpp"
#include "planner/validator.hpp"
#include "planner_test_support.hpp"

namespace explica::planner {
namespace {

using testing::load_ipc;

std::vector<std::string> names(const Task& task, const std::vector<FactId>& facts) {
  std::vector<std::string> out;
  for (FactId f : facts) out.push_back(task.fact_name(f));
  return out;
}

TEST(GoalAgenda, BlocksTowersAreBuiltFromTheBottom) {
  // FF 2.3 (`ff -i 127`) on probBLOCKS-6-0, goal tower c-b-a-e-f-d: entries (on f d), (on e f),
  // (on a e), (on b a), (on c b), one goal each.
  Task task = load_ipc("blocks", "probBLOCKS-6-0.pddl");
  const auto agenda = goal_agenda(task, task.goal());
  ASSERT_EQ(agenda.size(), 5u);
  const std::vector<std::string> expected = {"(on f d)", "(on e f)", "(on a e)", "(on b a)", "(on c b)"};
  for (std::size_t k = 0; k < agenda.size(); ++k) EXPECT_THAT(names(task, agenda[k]), ::testing::ElementsAre(expected[k]));
}

TEST(GoalAgenda, EveryGoalInExactlyOneEntry) {
  for (auto [dir, file] : {std::pair{"rovers", "p03.pddl"}, {"gripper", "prob02.pddl"}, {"blocks", "probBLOCKS-12-0.pddl"}}) {
    Task task = load_ipc(dir, file);
    std::vector<FactId> all;
    for (const auto& entry : goal_agenda(task, task.goal())) {
      EXPECT_FALSE(entry.empty()) << dir;
      all.insert(all.end(), entry.begin(), entry.end());
    }
    std::sort(all.begin(), all.end());
    EXPECT_EQ(all, task.goal().facts) << dir << "/" << file;
  }
  Goal none;
  EXPECT_TRUE(goal_agenda(load_ipc("gripper", "prob01.pddl"), none).empty());
}

TEST(GoalAgenda, ReasonableOrderingOfATower) {
  // (on b a) must come before (on c b): stacking b onto a needs a clear b, which (on c b) denies.
  Task task = load_ipc("blocks", "probBLOCKS-4-0.pddl");
  const Goal& goal = task.goal();
  const auto before = reasonable_orderings(task, goal);
  auto index = [&](const std::string& atom) {
    const FactId f = *task.find_fact(atom);
    return static_cast<std::size_t>(std::find(goal.facts.begin(), goal.facts.end(), f) - goal.facts.begin());
  };
  EXPECT_TRUE(before[index("(on b a)")][index("(on c b)")]);
  EXPECT_FALSE(before[index("(on c b)")][index("(on b a)")]);
}

// FF 2.3's plan lengths (built from FF-v2.3's sources, `ff -o domain.pddl -f probBLOCKS-N-0.pddl`),
// blocks 4-0 … 14-0; it does not solve 15-0 within 120 s.
const std::vector<std::pair<int, std::size_t>> kFf23BlocksLengths = {
    {4, 6}, {5, 12}, {6, 20}, {7, 20}, {8, 18}, {9, 30}, {10, 34}, {11, 34}, {12, 44}, {13, 42}, {14, 40}};

TEST(FfSearch, BlocksPlansNoLongerThanFf23) {
  for (auto [n, ff_length] : kFf23BlocksLengths) {
    if (testing::sanitize_build() && n > 10) continue;
    const std::string file = "probBLOCKS-" + std::to_string(n) + "-0.pddl";
    Task task = load_ipc("blocks", file);
    PlannerConfig config;
    config.limits.max_evaluations = 2'000'000;
    SearchResult r = solve_task(task, config);
    ASSERT_EQ(r.status, SearchStatus::solved) << file;
    EXPECT_TRUE(validate_plan(task, operator_names(task, r.plan)).valid) << file;
    EXPECT_LE(r.plan.size(), ff_length) << file << ": explica " << r.plan.size() << ", FF 2.3 " << ff_length;
  }
}

TEST(FfSearch, EachTechniqueSwitchesOffAndPlansStayValid) {
  Task task = load_ipc("blocks", "probBLOCKS-9-0.pddl");
  for (bool agenda : {true, false})
    for (bool deletion : {true, false}) {
      PlannerConfig config;
      config.techniques = {agenda, deletion};
      config.limits.max_evaluations = 2'000'000;
      SearchResult a = solve_task(task, config), b = solve_task(task, config);
      ASSERT_EQ(a.status, SearchStatus::solved) << config.name();
      EXPECT_TRUE(validate_plan(task, operator_names(task, a.plan)).valid) << config.name();
      EXPECT_EQ(a.plan, b.plan) << config.name() << ": not deterministic";
      EXPECT_EQ(a.counters.evaluations, b.counters.evaluations) << config.name();
    }
  PlannerConfig config;
  EXPECT_EQ(config.name(), "ff");
  config.techniques.goal_agenda = false;
  EXPECT_EQ(config.name(), "ff-no-agenda");
  config.techniques.added_goal_deletion = false;
  EXPECT_EQ(config.name(), "ff-no-agenda-no-goal-deletion");
  config.search = "gbfs";
  EXPECT_EQ(config.name(), "gbfs-ff");  // the techniques are FF's only
}

TEST(FfSearch, TheAgendaCutsSearchEffortAndGoalDeletionShortensPlans) {
  // Measured on blocks (FF 2.3's own observations, JAIR 14 §8): the agenda mostly spares the
  // search (8-0: 26 evaluations with it, 273 without; 11-0: 92 and 5,806), added-goal deletion
  // keeps the climb from destroying what it built (without the agenda, 11-0: 32 steps with it,
  // 46 without).
  std::uint64_t agenda_evaluations = 0, whole_goal_evaluations = 0;
  std::size_t pruned_length = 0, unpruned_length = 0;
  for (int n : {8, 11, 14}) {
    Task task = load_ipc("blocks", "probBLOCKS-" + std::to_string(n) + "-0.pddl");
    PlannerConfig config;
    agenda_evaluations += solve_task(task, config).counters.evaluations;
    config.techniques.goal_agenda = false;
    SearchResult pruned = solve_task(task, config);
    whole_goal_evaluations += pruned.counters.evaluations;
    pruned_length += pruned.plan.size();
    config.techniques.added_goal_deletion = false;
    unpruned_length += solve_task(task, config).plan.size();
  }
  EXPECT_LT(agenda_evaluations * 10, whole_goal_evaluations);
  EXPECT_LT(pruned_length, unpruned_length);
}

}  // namespace
}  // namespace explica::planner
