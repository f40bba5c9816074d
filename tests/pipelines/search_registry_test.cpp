// The consumer-list test of the search and heuristic registry (issue 34; planner/search/registry.hpp,
// stages/search_catalog.hpp): every registered search and heuristic reaches every consumer — the
// `explica plan` flags and help text, the stage parameter checks (solve, candidates), the solve
// stage and a real plan — and no consumer lists a name the registry does not have.  A search added
// to the registry but missed somewhere fails here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "formats/json_view.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "planner/search/registry.hpp"
#include "planner/task.hpp"
#include "stages/search_catalog.hpp"
#include "tests/pipelines/command_runner.hpp"

namespace explica {
namespace {

using ::testing::HasSubstr;

const std::string kDomain = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/domain.pddl";
const std::string kProblem = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/prob01.pddl";

TEST(SearchRegistry, EverySearchReachesEveryConsumer) {
  const std::string help = test::run_explica("plan --help").output;
  ASSERT_FALSE(stages::search_choices().empty());
  for (const auto& c : stages::search_choices()) {
    SCOPED_TRACE(c.name);
    EXPECT_THAT(help, HasSubstr(c.name + ": " + c.summary.substr(0, 20))) << "explica plan --help misses it";
    const test::CommandResult r = test::run_explica("plan " + kDomain + " " + kProblem + " -q --search " + c.name);
    if (c.needs_model) {
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_THAT(r.output, HasSubstr("needs --model")) << "explica plan --search refused it";
      continue;
    }
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("solved"));
    ASSERT_NE(planner::find_search(c.name), nullptr);
    EXPECT_EQ(pipelines::stage_parameter("solve", "search").problem(formats::Json(c.name)), std::nullopt);
    EXPECT_EQ(pipelines::stage_parameter("candidates", "searches").problem(formats::Json(c.name)), std::nullopt);
  }
  // The planner's searches are the catalog's first entries, in order.
  const auto names = planner::search_names();
  ASSERT_LE(names.size(), stages::search_choices().size());
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(stages::search_choices()[k].name, names[k]);
}

TEST(SearchRegistry, EveryHeuristicReachesEveryConsumer) {
  const std::string help = test::run_explica("plan --help").output;
  for (const auto& h : planner::heuristic_registry()) {
    const std::string name(h.name);
    SCOPED_TRACE(name);
    EXPECT_THAT(help, HasSubstr(name));
    EXPECT_EQ(pipelines::stage_parameter("solve", "heuristic").problem(formats::Json(name)), std::nullopt);
    const test::CommandResult r =
        test::run_explica("plan " + kDomain + " " + kProblem + " -q --search gbfs --heuristic " + name);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(planner::make_evaluator(name, planner::load_task_files(kDomain, kProblem)), nullptr);
  }
}

TEST(SearchRegistry, ConsumersListNothingUnregistered) {
  // The parameter tables' choices are the registry's names, no more.
  EXPECT_EQ(pipelines::stage_parameter("solve", "search").choices, planner::search_names());
  EXPECT_EQ(pipelines::stage_parameter("synthesize", "goal_agenda").name, "goal_agenda");
  EXPECT_EQ(pipelines::stage_parameter("solve", "heuristic").choices, planner::heuristic_names());
  EXPECT_EQ(pipelines::stage_parameter("candidates", "searches").items, planner::search_names());
  const test::CommandResult r = test::run_explica("plan " + kDomain + " " + kProblem + " --search dfs");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("dfs"));
  EXPECT_THROW(planner::make_evaluator("hmm", planner::load_task_files(kDomain, kProblem)), std::invalid_argument);
}

}  // namespace
}  // namespace explica
