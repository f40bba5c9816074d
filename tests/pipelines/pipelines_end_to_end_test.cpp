// Every pipeline of pipelines/ end to end at a tiny scale (--set shrinks the counts): it must
// write its record files, its CSV tables and its report page, and a second run must rerun nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;

class PipelineEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() / ("explica-pipeline-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(out_);
  }
  void TearDown() override { fs::remove_all(out_); }

  std::string pipeline(const std::string& name) const { return std::string(EXPLICA_SOURCE_DIR) + "/pipelines/" + name + ".toml"; }

  // Runs the pipeline twice; checks the report and that the second run was all cached.
  void run_twice(const std::string& name, const std::string& sets, const std::vector<std::string>& csvs,
                 const std::string& report_text, const std::string& page_name = "report.md") {
    const std::string args = pipeline(name) + " --out " + out_.string() + " " + sets;
    const auto first = test::run_explica("run " + args);
    ASSERT_EQ(first.exit_code, 0) << first.output;
    // Each step that ran says its throughput (records read and written per second).
    if (first.output.find(" records in ") != std::string::npos) {
      EXPECT_NE(first.output.find(" records/s in, "), std::string::npos) << first.output;
    }
    const std::string page = slurp(out_ / page_name);
    EXPECT_NE(page.find(report_text), std::string::npos) << page;
    for (const auto& csv : csvs) {
      const std::string table = slurp(out_ / "report" / csv);
      EXPECT_GT(std::count(table.begin(), table.end(), '\n'), 1) << csv << " has no rows";
    }
    const auto second = test::run_explica("run " + args);
    ASSERT_EQ(second.exit_code, 0) << second.output;
    EXPECT_NE(second.output.find(": 0 of "), std::string::npos) << "second run reran steps:\n" << second.output;
    EXPECT_EQ(test::run_explica("status " + args).exit_code, 0);
  }

  static std::string each(const std::string& pattern, int count, const std::string& value) {
    std::string out;
    for (int k = 1; k <= count; ++k) {
      std::string id = pattern;
      id.replace(id.find('#'), 1, std::to_string(k));
      out += " --set " + id + "=" + value;
    }
    return out;
  }

  static bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

  fs::path out_;
};

TEST_F(PipelineEndToEnd, Quickstart) {
  run_twice("quickstart", "--set train_problems.count=20 --set test_problems.count=6",
            {"quickstart.csv", "ratio.csv", "agreement.csv"}, "Predicted and ground-truth");
  const std::string page = slurp(out_ / "report.md");
  // The default labels come from a panel of simulated annotators: its agreement is reported, the
  // paper's claims are checked, and the mixed test set is not called "level 6".
  EXPECT_NE(page.find("Fleiss' κ"), std::string::npos) << page;
  EXPECT_NE(page.find("### The paper's claims, checked on this run"), std::string::npos) << page;
  EXPECT_NE(page.find("| ours | 1-6 | 6 |"), std::string::npos) << page;
  EXPECT_EQ(page.find("an identity, not a finding"), std::string::npos) << page;
  // Every CSV has a header line; the gnuplot scripts name files relative to their own folder.
  for (const auto& entry : fs::directory_iterator(out_ / "report")) {
    const std::string text = slurp(entry.path());
    if (entry.path().extension() == ".csv") {
      EXPECT_FALSE(text.empty() || std::isdigit(static_cast<unsigned char>(text[0]))) << entry.path();
    }
    if (entry.path().extension() == ".gp") {
      EXPECT_EQ(text.find(out_.string()), std::string::npos) << entry.path();
    }
  }
  // The HTML page beside the Markdown, with the figures inlined when gnuplot drew them.
  const std::string html = slurp(out_ / "report.html");
  EXPECT_NE(html.find("<table>"), std::string::npos);
  if (fs::exists(out_ / "report" / "ratio.svg")) {
    EXPECT_NE(html.find("<svg"), std::string::npos);
  } else {
    EXPECT_NE(html.find("not drawn"), std::string::npos);
  }
  // A changed parameter makes that step and what depends on it stale, and only those.
  const auto status = test::run_explica("status " + pipeline("quickstart") + " --out " + out_.string() +
                                        " --set train_problems.count=20 --set test_problems.count=6 --set model.c2=2");
  EXPECT_EQ(status.exit_code, 1);
  EXPECT_NE(status.output.find("model                    stale"), std::string::npos) << status.output;
  EXPECT_NE(status.output.find("train_features           fresh"), std::string::npos) << status.output;
}

TEST_F(PipelineEndToEnd, QuickstartWithTheExactLabelerSaysWhyPredictedIsTruth) {
  const auto run = test::run_explica("run " + pipeline("quickstart") + " --out " + out_.string() +
                                     " --set train_problems.count=60 --set test_problems.count=6"
                                     " --set '*labeled*.labeler=rover-oracle'");  // 20 plans are too few to learn it
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string page = slurp(out_ / "report.md");
  EXPECT_NE(page.find("an identity, not a finding"), std::string::npos) << page;
  EXPECT_NE(page.find("1 (exact labeler)"), std::string::npos) << page;
}

TEST_F(PipelineEndToEnd, Fig3) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  run_twice("fig3", "--set train_problems.count=30" + each("test_problems_#.count", 6, "3"),
            {"fig3.csv", "model-selection.csv"}, "Fig. 3");
  // The c2 that cross-validation chose, and the one each model file records.
  const std::string page = slurp(out_ / "report.md");
  EXPECT_NE(page.find("- **ours**: CV chose **c2 = "), std::string::npos) << page;
  EXPECT_NE(page.find("- model **ours model** was trained with c2 = "), std::string::npos) << page;
}

TEST_F(PipelineEndToEnd, Fig4) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  run_twice("fig4", "--set train_problems.count=30" + each("candidates_#.count", 6, "40"), {"fig4.csv"}, "EXPD-SELECT");
  const std::string page = slurp(out_ / "report.md");
  EXPECT_NE(page.find("RAND-SELECT < EXPD-SELECT < ORACLE-SELECT at every level"), std::string::npos) << page;
  EXPECT_NE(page.find("EXPD-SELECT and RAND-SELECT are alike at level 1"), std::string::npos) << page;
  EXPECT_NE(page.find("p (EXPD vs ORACLE)"), std::string::npos) << page;
}

TEST_F(PipelineEndToEnd, Fig5) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  run_twice("fig5", "--set train_problems.count=30" + each("problems_#.count", 6, "3"), {"fig5.csv"}, "FF-EXPD");
  EXPECT_NE(slurp(out_ / "report.md").find("Fig. 5: FF-EXPD (θ only) is significantly more explicable"), std::string::npos);
}

TEST_F(PipelineEndToEnd, Fig6AndCostOnTheSameData) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  const std::string sets = "--set train_problems.count=30" + each("problems_#.count", 6, "3");
  run_twice("fig6", sets, {"fig6.csv"}, "FF-EXPD");
  run_twice("cost", sets, {"cost.csv"}, "Plan length", "cost-report.md");
  EXPECT_NE(slurp(out_ / "cost-report.md").find("Plan cost: FF-EXPD's plans are longer"), std::string::npos);
  EXPECT_TRUE(fs::exists(out_ / "cost-report.html"));
  // cost reports on fig6's data: its page sits beside fig6's, which it leaves alone.
  EXPECT_NE(slurp(out_ / "report.md").find("Fig. 6"), std::string::npos);
}

TEST_F(PipelineEndToEnd, NoiseCurves) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  run_twice("noise", "--set train_problems.count=10 --set test_problems.count=4 --set candidates.count=40",
            {"noise.csv", "noise-paper.csv", "noise-ours.csv"}, "Label noise 0 → 30 %");
  const std::string page = slurp(out_ / "report.md");
  for (const char* row : {"| paper | 0 % |", "| paper | 30 % |", "| ours | 0 % |", "| ours | 30 % |"})
    EXPECT_NE(page.find(row), std::string::npos) << row << "\n" << page;
  EXPECT_NE(page.find("Our features predict the panel better than the paper's"), std::string::npos) << page;
}

TEST_F(PipelineEndToEnd, Blocks) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  run_twice("blocks", "--set train_permuted.per_plan=3", {"blocks.csv"}, "OPT");
}

// The own-domain template (issue 22 item 7) on IPC domains the code has no rules for: import,
// candidates, the causal panel, train, score, select and FF-EXPD, with the claims checked (they
// may hold or not: the test asserts they are checked and stated, not their outcome).
void expect_own_domain_report(const fs::path& out) {
  const std::string page = slurp(out / "report.md");
  EXPECT_NE(page.find("EXPD-SELECT chooses significantly better plans than RAND-SELECT"), std::string::npos) << page;
  EXPECT_NE(page.find("RAND-SELECT < EXPD-SELECT < ORACLE-SELECT at every level"), std::string::npos) << page;
  EXPECT_EQ(page.find("are alike at level 1"), std::string::npos) << "the paper's level claims on another domain";
  EXPECT_NE(page.find("FF-EXPD"), std::string::npos) << page;
  EXPECT_NE(page.find("Fleiss' κ"), std::string::npos) << page;
}

TEST_F(PipelineEndToEnd, OwnDomainOnGripper) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  run_twice("own-domain", "--set train_permuted.per_plan=3", {"selection.csv", "synthesis.csv"}, "Selection on your domain");
  expect_own_domain_report(out_);
  // The provenance: the files and their hashes, in the page and in the manifest.
  EXPECT_NE(slurp(out_ / "report.md").find("prob04.pddl"), std::string::npos);
  EXPECT_NE(slurp(out_ / "manifest.json").find("\"settings\""), std::string::npos);
  // Every plan of the held-out candidate sets was made by one of explica's searches and is valid.
  formats::RecordFileSource<formats::Plan> plans((out_ / "candidate_plans.rec").string());
  formats::Plan plan;
  std::size_t count = 0;
  while (plans.next(plan)) {
    ++count;
    EXPECT_EQ(plan.status, "solved") << plan.plan_id;
  }
  EXPECT_GE(count, 4u);
}

// Every IPC domain shipped with a tasks file (issue 31: typed and untyped, with and without action
// costs), at a small scale for CI: the template finishes with only the documented settings (the
// files; here also fewer copies and candidates), its verdicts are computed, FF-EXPD's plans
// differ from FF's on some held-out problem of some domain, and the untyped domains are permuted
// within inferred roles.
TEST_F(PipelineEndToEnd, OwnDomainOnEveryShippedDomain) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  const std::string ipc = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/";
  struct Domain {
    std::string folder, train, test;
    bool untyped;
  };
  const std::vector<Domain> domains = {
      {"logistics00", "probLOGISTICS-4-[01].pddl", "probLOGISTICS-5-?.pddl", true},
      {"blocks", "probBLOCKS-4-[01].pddl", "probBLOCKS-5-?.pddl", true},
      {"depot", "p01.pddl", "p0[23].pddl", true},
      {"rovers", "p0[12].pddl", "p0[3-5].pddl", false},
      {"elevators-opt08-strips", "p01.pddl", "p0[2-4].pddl", false},
      {"transport-opt08-strips", "p0[12].pddl", "p0[3-5].pddl", false},
  };
  std::size_t differing = 0;
  for (const auto& d : domains) {
    fs::remove_all(out_);
    const std::string f = ipc + d.folder + "/";
    const auto run = test::run_explica("run " + pipeline("own-domain") + " --out " + out_.string() +
                                       " --set '*_problems.domain_file=" + f + "domain.pddl' --set 'train_problems.problems=" +
                                       f + d.train + "' --set 'test_problems.problems=" + f + d.test +
                                       "' --set '*_labeled.tasks_file=" + f + "domain.tasks' --set train_permuted.per_plan=3"
                                       " --set candidate_plans.count=4");
    ASSERT_EQ(run.exit_code, 0) << d.folder << "\n" << run.output;
    expect_own_domain_report(out_);
    const std::string page = slurp(out_ / "report.md");
    EXPECT_NE(page.find("## Provenance"), std::string::npos) << page;
    EXPECT_NE(page.find("domain.tasks"), std::string::npos) << page;
    if (d.untyped) {
      EXPECT_NE(run.output.find("roles inferred from argument positions"), std::string::npos) << run.output;
    }
    const auto at = page.find("FF-EXPD's plan differs from FF's on ");
    ASSERT_NE(at, std::string::npos) << page;
    differing += std::stoul(page.substr(at + std::string("FF-EXPD's plan differs from FF's on ").size()));
  }
  EXPECT_GT(differing, 0u) << "FF-EXPD made FF's plan on every held-out problem of every domain";
}

TEST(ScoreCommand, PrintsEveryStepAndThetaBeta) {
  // Train a small model through the quickstart, then score one of its test plans from PDDL files.
  const fs::path out = fs::temp_directory_path() / ("explica-score-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string pipeline = std::string(EXPLICA_SOURCE_DIR) + "/pipelines/quickstart.toml";
  ASSERT_EQ(test::run_explica("run " + pipeline + " --out " + out.string() +
                              " --set train_problems.count=20 --set test_problems.count=2 --only train_problems "
                              "--only train_plans --only train_labeled --only train_features --only model")
                .exit_code,
            0);
  formats::RecordFileSource<formats::Problem> problems(out / "train_problems.rec");
  formats::Problem first;
  ASSERT_TRUE(problems.next(first));
  const fs::path domain = out / "domain.pddl", problem = out / "p.pddl", plan = out / "p.plan";
  std::ofstream(domain) << first.domain_pddl;
  std::ofstream(problem) << first.problem_pddl;
  const auto planned = test::run_explica("plan " + domain.string() + " " + problem.string() + " -o " + plan.string());
  ASSERT_EQ(planned.exit_code, 0) << planned.output;
  const auto r = test::run_explica("score " + domain.string() + " " + problem.string() + " " + plan.string() + " --model " +
                                   (out / "model.rec").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(START)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("theta "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("beta "), std::string::npos) << r.output;
  fs::remove_all(out);
}

}  // namespace
}  // namespace explica
