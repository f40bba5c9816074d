// Two hosts (issue 16, test b): two network namespaces joined by a veth pair that the test makes
// and removes itself (root only; only addresses 10.231.N.1/2 on that pair), Cyclone configured
// for that interface with a peer list.  The coordinator and one worker run in namespace A, a
// second worker in namespace B; B's end of the link is taken down mid-run: the coordinator
// names the lost worker, hands its shards to the other, and the run completes with a local
// run's content hashes.  Skipped, with the reason, where network namespaces are not allowed.
#include <gtest/gtest.h>

#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/pipelines/two_hosts.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

TEST(DistributedTwoHosts, RunCompletesWhenOneWorkersLinkGoesDown) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces (ip netns)";
  if (run_shell("command -v ip >/dev/null 2>&1").exit_code != 0) GTEST_SKIP() << "no `ip` command (iproute2)";
  TwoHosts hosts;
  if (!hosts.problem().empty()) GTEST_SKIP() << hosts.problem();
  ScratchDirectory dir("explica-distributed-hosts");
  const fs::path pipeline = write_small_pipeline(dir.path(), 80);
  const auto local = run_explica("run " + pipeline.string() + " --out " + (dir.path() / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.output;

  const std::string domain = test_domain(3);
  const std::map<std::string, std::string> env_a = {{"CYCLONEDDS_URI", "file://" + hosts.write_config(dir.path(), true).string()}};
  const std::map<std::string, std::string> env_b = {{"CYCLONEDDS_URI", "file://" + hosts.write_config(dir.path(), false).string()}};
  const std::vector<std::string> worker = {EXPLICA_BINARY, "worker", "--domain", domain, "--threads", "1", "--name"};
  ChildProcess near(concat(hosts.prefix_a(), concat(worker, {"near"})), dir.path() / "near", env_a);
  ChildProcess far(concat(hosts.prefix_b(), concat(worker, {"far"})), dir.path() / "far", env_b);
  ChildProcess run(concat(hosts.prefix_a(), {EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain",
                                             domain, "--min-workers", "2", "--shard-size", "4", "--wait", "20", "--out",
                                             (dir.path() / "D").string()}),
                   dir.path() / "run", env_a);
  // The far worker ran a shard across the link (so it holds more); then its link goes down.
  ASSERT_TRUE(far.wait_for_stderr("step train_plans shard", std::chrono::seconds(25)))
      << run.errors() << far.errors();
  const auto down = run_shell(hosts.in_b("ip link set " + hosts.veth_b() + " down") + " 2>&1");
  ASSERT_EQ(down.exit_code, 0) << down.output;
  ASSERT_EQ(run.wait(std::chrono::seconds(60)), 0) << run.errors();
  const std::string log = run.errors();
  EXPECT_NE(log.find("worker far (host"), std::string::npos) << log;
  EXPECT_NE(log.find("lost: its liveliness lease expired"), std::string::npos) << log;
  EXPECT_EQ(content_hashes(dir.path() / "D"), content_hashes(dir.path() / "local"));
}

}  // namespace
}  // namespace explica::test
