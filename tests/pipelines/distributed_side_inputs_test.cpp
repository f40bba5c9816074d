// Distributed runs that scale (issue 26, item 4): a worker keeps a step's side inputs (the model
// of score and synthesize) by content hash, so the model crosses the network once per worker,
// not once per shard, and a second run with the same worker sends it no more; and the
// coordinator waits without spinning (its service thread once spun on a DDS status it never
// reset, taking a core from the workers).  Outputs stay a local run's bytes.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

// CPU seconds (user + system) a live process has used so far, from /proc/PID/stat.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(in, line);
  std::istringstream fields(line.substr(line.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; fields >> field; ++i)
    if (i == 14 || i == 15) ticks += std::stod(field);
  return ticks / double(::sysconf(_SC_CLK_TCK));
}

TEST(DistributedSideInputs, AWorkerReceivesTheModelOnceAcrossShardsAndRuns) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  ScratchDirectory dir("explica-distributed-side");
  const fs::path pipeline = write_small_pipeline(dir.path(), 16);
  const std::string domain = test_domain(5);
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", loopback_config()}};
  const auto local = run_explica("run " + pipeline.string() + " --out " + (dir.path() / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.output;

  ChildProcess worker({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "keeper", "--threads", "1"},
                      dir.path() / "w", env);
  // The scores step: 20 plans in shards of 2, each naming the model by its hash.
  ChildProcess first({EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain", domain, "--shard-size",
                      "2", "--wait", "20", "--out", (dir.path() / "D").string()},
                     dir.path() / "first", env);
  ASSERT_EQ(first.wait(std::chrono::seconds(90)), 0) << first.errors();
  EXPECT_EQ(content_hashes(dir.path() / "D"), content_hashes(dir.path() / "local"));
  EXPECT_NE(first.errors().find("[scores] distributed: 10 shard(s)"), std::string::npos) << first.errors();
  EXPECT_NE(first.errors().find("side inputs sent 1 time(s)"), std::string::npos) << first.errors();
  EXPECT_EQ(count_of(worker.errors(), "received side input"), 1u) << worker.errors();

  // Another coordinator, the same worker: it holds the model, so it asks for nothing.
  ChildProcess second({EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain", domain, "--shard-size",
                       "2", "--wait", "20", "--force", "--only", "scores", "--out", (dir.path() / "D").string()},
                      dir.path() / "second", env);
  ASSERT_EQ(second.wait(std::chrono::seconds(60)), 0) << second.errors();
  EXPECT_EQ(content_hashes(dir.path() / "D"), content_hashes(dir.path() / "local"));
  EXPECT_EQ(second.errors().find("side inputs sent"), std::string::npos) << second.errors();
  EXPECT_EQ(count_of(worker.errors(), "received side input"), 1u) << worker.errors();
  worker.send_signal(SIGTERM);
  EXPECT_EQ(worker.wait(std::chrono::seconds(10)), 0) << worker.errors();
}

TEST(DistributedSideInputs, TheCoordinatorWaitsForItsWorkersWithoutSpinning) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  ScratchDirectory dir("explica-distributed-idle");
  const fs::path pipeline = write_small_pipeline(dir.path(), 8);
  const std::string domain = test_domain(6);
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", loopback_config()}};
  ChildProcess worker({EXPLICA_BINARY, "worker", "--domain", domain, "--name", "w", "--threads", "1"},
                      dir.path() / "w", env);
  // Two workers wanted, one there: the coordinator has matched it and waits (--wait) for another.
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain", domain, "--min-workers", "2",
                    "--wait", "30", "--out", (dir.path() / "D").string()},
                   dir.path() / "run", env);
  ASSERT_TRUE(run.wait_for_stderr("worker w (host", std::chrono::seconds(20))) << run.errors();
  const double before = cpu_seconds(run.pid());
  const auto started = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double used = cpu_seconds(run.pid()) - before;
  const double wall = std::chrono::duration<double>(Clock::now() - started).count();
  // Spinning, it used a whole core; waiting, a few ms a second (the bound leaves room for a
  // loaded machine's accounting).
  EXPECT_LT(used, 0.2 * wall) << used << " CPU s in " << wall << " s\n" << run.errors();
  run.send_signal(SIGTERM);
  run.wait(std::chrono::seconds(10));
  worker.send_signal(SIGTERM);
  worker.wait(std::chrono::seconds(10));
}

}  // namespace
}  // namespace explica::test
