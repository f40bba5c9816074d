// Torn last lines of the append-only files explica keeps (issue 24, item 1): a pipeline's
// history OUT/.explica/log/NAME.jsonl after a crash during an append.  A torn last line is
// dropped with a warning naming the file and the next version starts on a fresh line; damage
// on any other line stops `explica run` with file:line (exit 2) before any step runs.  The
// labeling journal's side is in serve_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "formats/json_view.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;
using explica::test::count;

namespace fs = std::filesystem;
using test::run_explica;

const std::string kSmall =
    " --set train_problems.count=24 --set test_problems.count=8 --set test_problems.max_hidden=3";

class TornHistory : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch_{"explica-torn-history"};
  fs::path out_ = scratch_.path() / "out";
  fs::path log_ = out_ / ".explica" / "log" / "quickstart.jsonl";

  test::CommandResult run(const std::string& extra = "") {
    return run_explica("run quickstart --out " + out_.string() + kSmall + " " + extra);
  }
  // Every file of the output folder (outputs, manifest, report) with its bytes and mtime.
  std::map<std::string, std::pair<std::string, fs::file_time_type>> files() const {
    std::map<std::string, std::pair<std::string, fs::file_time_type>> out;
    for (const auto& f : fs::directory_iterator(out_))
      if (f.is_regular_file()) out[f.path().filename().string()] = {slurp(f.path()), fs::last_write_time(f.path())};
    return out;
  }
};

TEST_F(TornHistory, ATornLastLineIsDroppedWithAWarningAndTheNextVersionIsReadable) {
  ASSERT_EQ(run().exit_code, 0);
  ASSERT_TRUE(fs::exists(log_));
  { std::ofstream(log_, std::ios::app | std::ios::binary) << R"({"version": )"; }  // a crash cut the append
  const auto r = run("--set model.c2=0.5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: " + log_.string() + ": line 2 is torn"), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "is torn"), 1u) << "one warning, before the steps: " << r.output;
  // The new version starts on a fresh line; the fragment is gone; every line is a whole entry.
  std::istringstream lines(slurp(log_));
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    const auto j = formats::Json::parse(line);
    EXPECT_EQ(j.at("version"), n) << line;
  }
  EXPECT_EQ(n, 2);
  const auto log = run_explica("log quickstart --out " + out_.string());
  ASSERT_EQ(log.exit_code, 0) << log.output;
  EXPECT_NE(log.output.find("version 2"), std::string::npos) << log.output;
  EXPECT_EQ(log.output.find("is torn"), std::string::npos) << "nothing torn is left: " << log.output;
}

TEST_F(TornHistory, DamageInTheMiddleStopsTheRunWithFileAndLineBeforeAnyStepRuns) {
  ASSERT_EQ(run().exit_code, 0);
  const std::string entry = slurp(log_);
  { std::ofstream(log_, std::ios::trunc | std::ios::binary) << "{\"version\": 1, \"time\": \n" << entry; }
  const auto before = files();
  fs::remove(out_ / "model.rec");  // a run would remake it: it must not get that far
  const auto r = run("--set model.c2=0.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(log_.string() + ":1: "), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 0u) << r.output;
  EXPECT_EQ(count(r.output, "restored"), 0u) << r.output;
  EXPECT_FALSE(fs::exists(out_ / "model.rec")) << "no step ran";
  auto after = files();
  auto expected = before;
  expected.erase("model.rec");
  EXPECT_EQ(after, expected) << "no output, manifest or report was written";
  EXPECT_EQ(slurp(log_), "{\"version\": 1, \"time\": \n" + entry) << "the log is left for the user to mend";
}

TEST_F(TornHistory, AWholeLastLineWithoutItsNewlineIsKept) {
  ASSERT_EQ(run().exit_code, 0);
  std::string text = slurp(log_);
  ASSERT_EQ(text.back(), '\n');
  text.pop_back();  // written by hand, or by a tool that leaves no final newline
  { std::ofstream(log_, std::ios::trunc | std::ios::binary) << text; }
  const auto r = run("--set model.c2=0.5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("is torn"), std::string::npos) << r.output;
  const auto log = slurp(log_);
  EXPECT_EQ(log.substr(0, text.size() + 1), text + "\n");
  EXPECT_EQ(count(log, "\n"), 2u);
}

}  // namespace
}  // namespace explica
