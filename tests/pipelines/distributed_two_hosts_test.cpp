// Two hosts (issue 16, test b): two network namespaces joined by a veth pair that the test makes
// and removes itself (root only; only addresses 10.231.N.1/2 on that pair), Cyclone configured
// for that interface with a peer list.  The coordinator and one worker run in namespace A, a
// second worker in namespace B; B's end of the link is taken down mid-run: the coordinator
// names the lost worker, hands its shards to the other, and the run completes with a local
// run's content hashes.  Skipped, with the reason, where network namespaces are not allowed.
#include <gtest/gtest.h>

#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

// The namespaces and the veth pair; removed (with everything in them) on destruction.
class TwoHosts {
 public:
  TwoHosts() {
    const int n = ::getpid() % 250;
    a_ = "explica-dA-" + std::to_string(::getpid());
    b_ = "explica-dB-" + std::to_string(::getpid());
    veth_a_ = "exdA" + std::to_string(::getpid() % 100000);
    veth_b_ = "exdB" + std::to_string(::getpid() % 100000);
    address_a_ = "10.231." + std::to_string(n) + ".1";
    address_b_ = "10.231." + std::to_string(n) + ".2";
    const auto made = run_shell("ip netns add " + a_ + " 2>&1 && ip netns add " + b_ + " 2>&1");
    if (made.exit_code != 0) {
      problem_ = "ip netns add is not permitted here: " + made.output;
      return;
    }
    const std::string setup =
        "ip link add " + veth_a_ + " netns " + a_ + " type veth peer name " + veth_b_ + " netns " + b_ + " && " +
        in_a("ip addr add " + address_a_ + "/24 dev " + veth_a_) + " && " + in_a("ip link set " + veth_a_ + " up") +
        " && " + in_a("ip link set lo up") + " && " + in_b("ip addr add " + address_b_ + "/24 dev " + veth_b_) +
        " && " + in_b("ip link set " + veth_b_ + " up") + " && " + in_b("ip link set lo up") + " 2>&1";
    const auto done = run_shell(setup);
    if (done.exit_code != 0) problem_ = "cannot set up the veth pair: " + done.output;
  }
  ~TwoHosts() { run_shell("ip netns del " + a_ + " 2>/dev/null; ip netns del " + b_ + " 2>/dev/null"); }

  const std::string& problem() const { return problem_; }
  std::string in_a(const std::string& command) const { return "ip netns exec " + a_ + " " + command; }
  std::string in_b(const std::string& command) const { return "ip netns exec " + b_ + " " + command; }
  std::vector<std::string> prefix_a() const { return {"ip", "netns", "exec", a_}; }
  std::vector<std::string> prefix_b() const { return {"ip", "netns", "exec", b_}; }
  const std::string& veth_b() const { return veth_b_; }

  // A Cyclone config for one end: that address only, no multicast, both ends as peers.
  fs::path write_config(const fs::path& dir, bool end_a) const {
    const fs::path path = dir / (end_a ? "cyclone-a.xml" : "cyclone-b.xml");
    std::ofstream out(path);
    out << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\"><General><Interfaces>"
        << "<NetworkInterface address=\"" << (end_a ? address_a_ : address_b_) << "\"/></Interfaces>"
        << "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
        << "<MaxAutoParticipantIndex>16</MaxAutoParticipantIndex><Peers><Peer address=\"" << address_a_
        << "\"/><Peer address=\"" << address_b_ << "\"/></Peers><LeaseDuration>3 s</LeaseDuration></Discovery>"
        << "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing></Domain></CycloneDDS>\n";
    return path;
  }

 private:
  std::string a_, b_, veth_a_, veth_b_, address_a_, address_b_, problem_;
};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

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
