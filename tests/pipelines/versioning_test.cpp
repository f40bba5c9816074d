// Dataset versioning as a DVC user expects it (issue 15), through the `explica` binary on the
// quickstart pipeline shrunk by --set: exact transitive status and --dry-run with reasons, the
// stat cache and --verify, the content-addressed cache and run cache (change and change back
// reruns nothing), history (log, diff, checkout, gc), a folder remote (push, pull), --only
// --downstream, stage-version reprocessing, lineage, threads outside the identity, -j N.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "formats/dataset_manifest.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/runner/pipeline_runner.hpp"
#include "pipelines/versioning/object_store.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;
using explica::test::count;

namespace fs = std::filesystem;
using test::run_explica;

bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

// The quickstart at a few seconds' scale.
const std::string kSmall =
    " --set train_problems.count=24 --set test_problems.count=8 --set test_problems.max_hidden=3";

class Versioning : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch_{"explica-versioning"};
  fs::path out_ = scratch_.path() / "out";

  std::string args(const fs::path& out, const std::string& extra = "") const {
    return "quickstart --out " + out.string() + kSmall + " " + extra;
  }
  test::CommandResult run(const std::string& extra = "", const fs::path& out = {}) {
    return run_explica("run " + args(out.empty() ? out_ : out, extra));
  }
  test::CommandResult status(const std::string& extra = "", const fs::path& out = {}) {
    return run_explica("status " + args(out.empty() ? out_ : out, extra));
  }
  std::string line_of(const std::string& text, const std::string& step) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind(step + " ", 0) == 0) return line;
    return {};
  }
  std::map<std::string, std::string> outputs(const fs::path& out) {
    std::map<std::string, std::string> files;
    for (const auto& f : fs::directory_iterator(out))
      if (f.path().extension() == ".rec") files[f.path().filename().string()] = slurp(f.path());
    return files;
  }
};

TEST_F(Versioning, StatusIsTransitiveAndDryRunListsTheSameSteps) {
  ASSERT_EQ(run().exit_code, 0);
  auto s = status();
  EXPECT_EQ(s.exit_code, 0) << s.output;
  s = status("--set model.c2=0.5");
  EXPECT_EQ(s.exit_code, 1) << s.output;
  EXPECT_NE(line_of(s.output, "model").find("stale"), std::string::npos) << s.output;
  EXPECT_NE(line_of(s.output, "model").find("parameter c2 1.0 → 0.5"), std::string::npos) << s.output;
  EXPECT_NE(line_of(s.output, "scores").find("input model reruns"), std::string::npos) << s.output;
  for (const char* fresh : {"train_problems", "train_plans", "train_labeled", "train_features", "test_problems",
                            "test_plans", "test_labeled"})
    EXPECT_NE(line_of(s.output, fresh).find("fresh"), std::string::npos) << fresh << "\n" << s.output;
  const auto dry = run("--set model.c2=0.5 --dry-run");
  EXPECT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_EQ(count(dry.output, "] would run:"), 2u) << dry.output;
  EXPECT_NE(dry.output.find("[model] would run: parameter c2 1.0 → 0.5"), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("[scores] would run: input model reruns"), std::string::npos) << dry.output;
  // And the run executes exactly those two.
  const auto real = run("--set model.c2=0.5");
  EXPECT_EQ(count(real.output, "running stage"), 2u) << real.output;
}

TEST_F(Versioning, DryRunAndStatusCheckOverridesAsTheRunDoes) {
  for (const char* bad : {"--set model.foo=1", "--set model.c2=abc"}) {
    EXPECT_EQ(run(std::string(bad) + " --dry-run").exit_code, 2) << bad;
    EXPECT_EQ(run(bad).exit_code, 2) << bad;
    EXPECT_EQ(status(bad).exit_code, 2) << bad;
  }
  EXPECT_FALSE(fs::exists(out_));  // a refused dry run touches nothing
}

TEST_F(Versioning, ChangeAndChangeBackRestoresFromTheCache) {
  ASSERT_EQ(run().exit_code, 0);
  const auto first = outputs(out_);
  ASSERT_EQ(run("--set model.c2=0.5").exit_code, 0);
  const auto back = run("--set model.c2=1");
  ASSERT_EQ(back.exit_code, 0) << back.output;
  EXPECT_EQ(count(back.output, "running stage"), 0u) << back.output;
  EXPECT_NE(back.output.find("[model] restored from cache"), std::string::npos) << back.output;
  EXPECT_NE(back.output.find("[scores] restored from cache"), std::string::npos) << back.output;
  EXPECT_EQ(outputs(out_), first);
  EXPECT_EQ(status().exit_code, 0);
}

TEST_F(Versioning, FlippedByteIsReportedAndRepaired) {
  ASSERT_EQ(run().exit_code, 0);
  const auto first = outputs(out_);
  const fs::path file = out_ / "test_plans.rec";
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);  // in place, as dd conv=notrunc
    const auto middle = static_cast<std::streamoff>(fs::file_size(file) / 2);
    f.seekg(middle);
    char c = 0;
    f.get(c);
    f.seekp(middle);
    f.put(static_cast<char>(c ^ 0x20));
  }
  const auto s = status();
  EXPECT_EQ(s.exit_code, 1) << s.output;
  EXPECT_NE(line_of(s.output, "test_plans").find("output changed on disk"), std::string::npos) << s.output;
  const auto r = run();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The hard-linked cached object was written through too: it is found damaged and the step reruns.
  EXPECT_NE(r.output.find("[test_plans] running stage"), std::string::npos) << r.output;
  EXPECT_EQ(outputs(out_), first);
  EXPECT_EQ(status().exit_code, 0);
  // And the cache holds the right bytes under that name again (a later push or restore uses them).
  const auto m = formats::DatasetManifest::load(out_ / "manifest.json");
  EXPECT_TRUE(pipelines::versioning::ObjectStore(out_ / ".cache").verify(m.steps.at("test_plans").file_hash));
}

TEST_F(Versioning, StatCacheTrustsUnchangedStatAndVerifyReadsEveryByte) {
  ASSERT_EQ(run().exit_code, 0);
  ASSERT_EQ(status().exit_code, 0);  // hashes the fresh outputs once
  sleep(0);
  const fs::path file = out_ / "train_labeled.rec";
  struct ::stat before {};
  ASSERT_EQ(::stat(file.c_str(), &before), 0);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(file) / 2));
    f.put('\x7f');
  }
  // Put the stat back as it was: only reading the bytes can tell.
  const struct timespec times[2] = {before.st_atim, before.st_mtim};
  ASSERT_EQ(::utimensat(AT_FDCWD, file.c_str(), times, 0), 0);
  EXPECT_EQ(status().exit_code, 0) << "the stat cache trusts an unchanged stat, as git's index does";
  const auto v = status("--verify");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_NE(line_of(v.output, "train_labeled").find("output changed on disk"), std::string::npos) << v.output;
}

TEST_F(Versioning, DeletedOutputIsRestoredAndNothingDownstreamReruns) {
  ASSERT_EQ(run().exit_code, 0);
  fs::remove(out_ / "test_plans.rec");
  const auto s = status();
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(line_of(s.output, "test_plans").find("restorable"), std::string::npos) << s.output;
  EXPECT_NE(line_of(s.output, "test_labeled").find("fresh"), std::string::npos) << s.output;
  const auto r = run();
  EXPECT_NE(r.output.find("[test_plans] restored from cache"), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 0u) << r.output;
}

TEST_F(Versioning, PushThenPullIntoAnotherFolderRunsNoStage) {
  ASSERT_EQ(run().exit_code, 0);
  const fs::path remote = scratch_.path() / "remote";
  EXPECT_EQ(run_explica("push " + args(out_) + " --remote " + remote.string()).exit_code, 2) << "remote must exist";
  fs::create_directories(remote);
  const auto push = run_explica("push quickstart --out " + out_.string() + " --remote " + remote.string());
  ASSERT_EQ(push.exit_code, 0) << push.output;
  EXPECT_NE(push.output.find("pushed 9 objects"), std::string::npos) << push.output;
  const auto again = run_explica("push quickstart --out " + out_.string() + " --remote " + remote.string());
  EXPECT_NE(again.output.find("pushed 0 objects"), std::string::npos) << again.output;
  const fs::path other = scratch_.path() / "other";
  const auto pull = run_explica("pull " + args(other) + " --remote " + remote.string());
  ASSERT_EQ(pull.exit_code, 0) << pull.output;
  EXPECT_NE(pull.output.find("pulled 9 objects"), std::string::npos) << pull.output;
  const auto r = run("", other);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 0u) << r.output;
  EXPECT_EQ(count(r.output, "] restored from cache"), 9u) << r.output;
  EXPECT_EQ(outputs(other), outputs(out_));
  for (const auto& f : fs::recursive_directory_iterator(remote))
    EXPECT_EQ(f.path().filename().string().find(".tmp-"), std::string::npos) << f.path();
}

TEST_F(Versioning, PullRefusesAnObjectDamagedInTheRemote) {
  ASSERT_EQ(run().exit_code, 0);
  const fs::path remote = scratch_.path() / "remote";
  fs::create_directories(remote);
  ASSERT_EQ(run_explica("push quickstart --out " + out_.string() + " --remote " + remote.string()).exit_code, 0);
  const auto manifest = formats::DatasetManifest::load(out_ / "manifest.json");
  const std::string hash = manifest.steps.at("model").file_hash;
  const fs::path object = remote / "objects" / hash.substr(0, 2) / hash.substr(2);
  fs::permissions(object, fs::perms::owner_write, fs::perm_options::add);
  { std::ofstream(object, std::ios::binary | std::ios::app) << "x"; }
  const fs::path other = scratch_.path() / "other";
  const auto pull = run_explica("pull " + args(other) + " --remote " + remote.string());
  EXPECT_EQ(pull.exit_code, 2) << pull.output;
  EXPECT_NE(pull.output.find("damaged"), std::string::npos) << pull.output;
  const fs::path local = other / ".cache" / "objects" / hash.substr(0, 2);
  if (fs::exists(local))
    for (const auto& f : fs::directory_iterator(local)) ADD_FAILURE() << "left behind: " << f.path();
}

TEST_F(Versioning, LogDiffCheckoutAndGc) {
  ASSERT_EQ(run().exit_code, 0);
  const auto v1 = outputs(out_);
  ASSERT_EQ(run("--set model.c2=0.5").exit_code, 0);
  ASSERT_EQ(run("--set model.c2=0.5").exit_code, 0);  // nothing changed: no new version
  ASSERT_EQ(run("--set model.c2=0.25").exit_code, 0);
  const auto log = run_explica("log quickstart --out " + out_.string());
  ASSERT_EQ(log.exit_code, 0) << log.output;
  EXPECT_NE(log.output.find("version 3"), std::string::npos) << log.output;
  EXPECT_EQ(log.output.find("version 4"), std::string::npos) << log.output;
  EXPECT_NE(log.output.find("model.c2 0.5 → 0.25"), std::string::npos) << log.output;
  const auto diff = run_explica("diff quickstart 1 2 --out " + out_.string());
  ASSERT_EQ(diff.exit_code, 0) << diff.output;
  EXPECT_NE(diff.output.find("model: output"), std::string::npos) << diff.output;
  EXPECT_NE(diff.output.find("parameter c2 1.0 → 0.5"), std::string::npos) << diff.output;
  EXPECT_NE(diff.output.find("mean θ"), std::string::npos) << diff.output;
  EXPECT_EQ(diff.output.find("train_plans"), std::string::npos) << diff.output;
  const auto co = run_explica("checkout quickstart 1 --out " + out_.string());
  ASSERT_EQ(co.exit_code, 0) << co.output;
  EXPECT_EQ(count(co.output, "running stage"), 0u);
  EXPECT_EQ(outputs(out_), v1);
  EXPECT_TRUE(fs::exists(out_ / "report.md"));
  EXPECT_EQ(status().exit_code, 0) << "version 1 is the definition's parameters";
  // Keep only the newest version (and the checked-out outputs): version 2's model and scores go.
  const auto gc = run_explica("gc quickstart --keep 1 --out " + out_.string());
  ASSERT_EQ(gc.exit_code, 0) << gc.output;
  EXPECT_NE(gc.output.find("removed 2 objects"), std::string::npos) << gc.output;
  EXPECT_EQ(gc.output.find("(0 bytes freed)"), std::string::npos) << gc.output;
  const auto gone = run_explica("checkout quickstart 2 --out " + out_.string());
  EXPECT_EQ(gone.exit_code, 2) << gone.output;
  EXPECT_NE(gone.output.find("not in the cache"), std::string::npos) << gone.output;
  EXPECT_EQ(outputs(out_), v1) << "a refused checkout changes nothing";
}

TEST_F(Versioning, OnlyDownstreamRunsTheStepAndWhatDependsOnIt) {
  ASSERT_EQ(run().exit_code, 0);
  const auto r = run("--only test_labeled --downstream --force");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 2u) << r.output;
  EXPECT_NE(r.output.find("[test_labeled] running stage"), std::string::npos);
  EXPECT_NE(r.output.find("[scores] running stage"), std::string::npos);
  EXPECT_EQ(run("--downstream").exit_code, 2) << "--downstream needs --only";
}

TEST_F(Versioning, BumpedStageVersionReprocessesItsStepsAndTheirDependents) {
  ASSERT_EQ(run().exit_code, 0);
  auto p = pipelines::load_pipeline(pipelines::resolve_pipeline_path(std::string(EXPLICA_SOURCE_DIR) + "/pipelines/quickstart.toml"));
  p.output_dir = out_;
  for (const char* o : {"train_problems.count=24", "test_problems.count=8", "test_problems.max_hidden=3"})
    pipelines::apply_override(p, o);
  pipelines::StageKind label = *pipelines::find_stage_kind("label");
  const int old_version = label.version;
  label.version = old_version + 1;
  pipelines::add_stage_kind(label);
  const auto statuses = pipelines::pipeline_status(p);
  label.version = old_version;
  std::map<std::string, std::string> reason;
  for (const auto& s : statuses) reason[s.id] = s.state == pipelines::StepState::Fresh ? "fresh" : s.reason;
  const std::string bump = "stage label version " + std::to_string(old_version) + " → " + std::to_string(old_version + 1);
  EXPECT_EQ(reason["train_labeled"], bump);
  EXPECT_EQ(reason["test_labeled"], bump);
  EXPECT_EQ(reason["train_features"], "input train_labeled reruns");
  EXPECT_EQ(reason["model"], "input train_features reruns");
  EXPECT_EQ(reason["scores"], "input model, test_labeled reruns");
  for (const char* fresh : {"train_problems", "train_plans", "test_problems", "test_plans"}) EXPECT_EQ(reason[fresh], "fresh");
  pipelines::add_stage_kind(label);  // as it was
}

TEST_F(Versioning, LineageAndRecordsStatNameTheRunThatMadeAFile) {
  ASSERT_EQ(run().exit_code, 0);
  const auto manifest = formats::DatasetManifest::load(out_ / "manifest.json");
  const auto stat = run_explica("records stat " + (out_ / "scores.rec").string());
  ASSERT_EQ(stat.exit_code, 0) << stat.output;
  EXPECT_NE(stat.output.find("pipeline        quickstart"), std::string::npos) << stat.output;
  EXPECT_NE(stat.output.find("step            scores"), std::string::npos) << stat.output;
  EXPECT_NE(stat.output.find("run id          " + manifest.steps.at("scores").run_id), std::string::npos) << stat.output;
  EXPECT_NE(stat.output.find("input           model " + manifest.steps.at("model").content_hash), std::string::npos)
      << stat.output;
  const auto lineage = run_explica("lineage quickstart scores --out " + out_.string());
  ASSERT_EQ(lineage.exit_code, 0) << lineage.output;
  for (const char* step : {"scores:", "model <- model:", "plans <- test_labeled:", "problems <- test_problems:",
                           "problems <- train_problems:"})
    EXPECT_NE(lineage.output.find(step), std::string::npos) << step << "\n" << lineage.output;
  EXPECT_EQ(lineage.output.find("differs"), std::string::npos) << lineage.output;
  EXPECT_EQ(run_explica("lineage quickstart nosuch --out " + out_.string()).exit_code, 2);
}

TEST_F(Versioning, ThreadsAreNotIdentityAndParallelRunsMakeTheSameBytes) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  ASSERT_EQ(run("-j 1").exit_code, 0);
  // threads is not identity: another count is the same run.
  EXPECT_EQ(status("--set train_labeled.threads=3").exit_code, 0);
  const fs::path parallel = scratch_.path() / "parallel";
  const auto r = run("-j 3", parallel);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(outputs(parallel), outputs(out_));
}

}  // namespace
}  // namespace explica
