// explica run --distributed on loopback with three `explica worker`s, one killed with SIGKILL in
// the middle of a step: the run completes, names the lost worker, and every step's content hash
// equals a local run's (issue 16, test a).  Also: with no worker at all, the run stops after
// --wait seconds with a clear message.
#include <gtest/gtest.h>

#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

TEST(DistributedWorkerLoss, RunSurvivesAWorkerKilledMidStepWithLocalRunHashes) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  ScratchDirectory dir("explica-distributed-loss");
  const fs::path pipeline = write_small_pipeline(dir.path());
  const std::string domain = test_domain();
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", loopback_config()}};

  const auto local = run_explica("run " + pipeline.string() + " --out " + (dir.path() / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.output;

  ChildProcess w1({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "doomed", "--threads", "1"},
                  dir.path() / "w1", env);
  ChildProcess w2({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "w2", "--threads", "1"}, dir.path() / "w2",
                  env);
  ChildProcess w3({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "w3", "--threads", "1"}, dir.path() / "w3",
                  env);
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain", domain, "--min-workers",
                    "3", "--shard-size", "4", "--wait", "20", "--out", (dir.path() / "D").string()},
                   dir.path() / "run", env);
  // Mid-step: once the doomed worker finished a shard of the solve step, it holds the next ones.
  ASSERT_TRUE(w1.wait_for_stderr("step train_plans shard", std::chrono::seconds(25))) << run.errors() << w1.errors();
  w1.kill_hard();
  const int code = run.wait(std::chrono::seconds(60));
  const std::string log = run.errors();
  ASSERT_EQ(code, 0) << log;
  EXPECT_NE(log.find("worker doomed (host"), std::string::npos) << log;
  EXPECT_NE(log.find("lost: its liveliness lease expired"), std::string::npos) << log;
  EXPECT_NE(log.find("shards done, "), std::string::npos) << log;  // progress per step
  const auto expected = content_hashes(dir.path() / "local");
  ASSERT_EQ(expected.size(), 9u);
  EXPECT_EQ(content_hashes(dir.path() / "D"), expected);
  // The surviving workers leave cleanly on SIGTERM.
  w2.send_signal(SIGTERM);
  w3.send_signal(SIGTERM);
  EXPECT_EQ(w2.wait(std::chrono::seconds(10)), 0) << w2.errors();
  EXPECT_EQ(w3.wait(std::chrono::seconds(10)), 0) << w3.errors();
}

TEST(DistributedWorkerLoss, WithoutAnyWorkerTheRunStopsAfterWait) {
  ScratchDirectory dir("explica-distributed-nowork");
  const fs::path pipeline = write_small_pipeline(dir.path(), 8);
  const auto result = run_explica("run " + pipeline.string() + " --distributed --domain " + test_domain(1) +
                                  " --wait 1 --out " + (dir.path() / "D").string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("0 of 1 worker(s) (--min-workers) joined DDS domain"), std::string::npos)
      << result.output;
  EXPECT_FALSE(fs::exists(dir.path() / "D" / "train_problems.rec"));
}

}  // namespace
}  // namespace explica::test
