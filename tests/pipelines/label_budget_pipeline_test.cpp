// pipelines/label-budget.toml (issue 37) end to end at a tiny scale: the simulated labeling study
// on rover, heavy blocks and IPC gripper writes its LabelBudgetPoint records, the curves per
// strategy, the plots, and the report's claims (uncertainty against random, the goal of half the
// labels) computed for every domain; a second run reruns nothing.  The test asserts that the
// claims are checked and stated, not their outcome (a handful of plans decides nothing).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "formats/record_file_stream.hpp"
#include "stages/select_for_labeling.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

TEST(LabelBudgetPipeline, TheSimulatedStudyReportsLabelsNeededPerOrderWithPairedTests) {
  if (std::getenv("EXPLICA_SANITIZE_BUILD")) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  test::ScratchDirectory scratch("explica-label-budget");
  const fs::path out = scratch.path() / "out";
  const std::string args =
      std::string(EXPLICA_SOURCE_DIR) + "/pipelines/label-budget.toml --out " + out.string() +
      " --set rover_pool_problems.count=24 --set rover_test_problems.count=8"
      " --set blocks_pool_problems.count=16 --set blocks_test_problems.count=6"
      " --set 'gripper_problems.problems=" + std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/prob0[1-2].pddl'"
      " --set gripper_pool_permuted.per_plan=2 --set gripper_test_permuted.per_plan=1"
      " --set '*_budget.repetitions=2' --set '*_budget.batch=4' --set '*_budget.seed_plans=3'";
  const auto first = test::run_explica("run " + args);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  // Per domain: one "all" point per repetition, and each strategy's rounds from the seed set on,
  // the labeled plans growing by the batch, the chosen plans named with their reasons.
  for (const std::string domain : {"rover", "blocks", "gripper"}) {
    formats::RecordFileSource<stages::LabelBudgetPoint> points((out / (domain + "_budget.rec")).string());
    stages::LabelBudgetPoint p;
    std::map<std::string, std::size_t> count;
    std::set<std::string> chosen_in_repetition0;
    while (points.next(p)) {
      ++count[p.strategy];
      if (p.strategy == "all") {
        EXPECT_EQ(p.labeled_plans, p.pool_plans) << domain;
        continue;
      }
      EXPECT_EQ(p.labeled_plans, p.round == 0 ? 3u : std::min<std::uint64_t>(3 + 4 * p.round, p.pool_plans)) << domain;
      EXPECT_EQ(p.chosen.empty(), p.round == 0) << domain;
      for (const auto& kv : p.chosen) {
        EXPECT_EQ(kv.value.rfind(p.strategy == "uncertainty" ? "score=" : "position=", 0), 0u) << kv.value;
        if (p.strategy == "uncertainty" && p.repetition == 0) {
          EXPECT_TRUE(chosen_in_repetition0.insert(kv.key).second) << domain << ": " << kv.key << " chosen twice";
        }
      }
      EXPECT_GE(p.accuracy, 0.0);
      EXPECT_LE(p.accuracy, 1.0);
      EXPECT_EQ(std::isnan(p.beta_error), domain == "blocks") << domain << ": β only with next labels";
    }
    EXPECT_EQ(count["all"], 2u) << domain;
    EXPECT_GE(count["uncertainty"], 4u) << domain;
    EXPECT_EQ(count["uncertainty"], count["random"]) << domain;
  }
  const std::string page = test::slurp(out / "report.md");
  for (const std::string domain : {"rover", "blocks", "gripper"}) {
    EXPECT_NE(page.find("### " + domain), std::string::npos) << page;
    EXPECT_NE(page.find(domain + ": uncertainty order reaches the target |θ_CRF − θ*| with fewer labels than random order"),
              std::string::npos)
        << page;
    EXPECT_NE(page.find(domain + ": the goal — the target |θ_CRF − θ*| with at most 50 % of the labels"), std::string::npos)
        << page;
    EXPECT_TRUE(fs::exists(out / "report" / ("label-budget-" + domain + "-uncertainty.csv"))) << domain;
    EXPECT_TRUE(fs::exists(out / "report" / ("label-budget-" + domain + "-error.gp"))) << domain;
  }
  EXPECT_NE(page.find("rover: the goal — the target |β_CRF − β*|"), std::string::npos) << page;
  EXPECT_EQ(page.find("blocks: the goal — the target |β_CRF − β*|"), std::string::npos) << "blocks has no β";
  EXPECT_NE(page.find("paired t-test over 2 repetitions p = "), std::string::npos) << page;
  EXPECT_EQ(page.find("**By construction:**"), std::string::npos) << "the shipped features do not compute the rule";
  if (fs::exists(out / "report" / "label-budget-rover-error.svg")) {
    EXPECT_NE(page.find("![Labels needed"), std::string::npos);
  }
  const std::string table = test::slurp(out / "report" / "label-budget.csv");
  EXPECT_NE(table.find("rover,theta_error,uncertainty,2,"), std::string::npos) << table;
  const auto second = test::run_explica("run " + args);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find(": 0 of "), std::string::npos) << "second run reran steps:\n" << second.output;
}

}  // namespace
}  // namespace explica
