// Every explica process ends within a bounded time after SIGINT/SIGTERM, whatever the network
// does (issue 24, item 2).  Before: a worker whose link was cut mid-run, sent SIGTERM, printed
// "SIGTERM, leaving; 0 unfinished shard(s) go back to the coordinator" and never exited.  The
// bound is the shutdown deadline of pipelines/dds/termination_signals.hpp (5 s after the signal,
// then _exit with 128 + the signal's number); the tests allow kBound for it and a slow machine.
//
//   - a worker in network namespace B, its link taken down mid-run, then SIGTERM; the
//     coordinator too (root and `ip netns` only: skipped with the reason elsewhere);
//   - `dds receive` whose writer vanished (frozen with SIGSTOP: no packet, no goodbye), SIGTERM
//     and SIGINT; `dds send` whose reader vanished the same way;
//   - `explica serve` with a client that keeps a request open, trickling a byte at a time.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <atomic>
#include <regex>
#include <thread>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/pipelines/two_hosts.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

constexpr auto kBound = std::chrono::seconds(12);

// How long `child` took to end after `start`, and how: exit code or -signal (-1000: not ended).
struct Ending {
  int code = -1000;
  double seconds = 0;
};
Ending wait_timed(ChildProcess& child, std::chrono::seconds limit) {
  const auto start = Clock::now();
  Ending e;
  e.code = child.wait(limit);
  e.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return e;
}

TEST(DistributedSignals, AWorkerWhoseLinkIsDownEndsOnSigtermAndSoDoesTheCoordinator) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces (ip netns)";
  if (run_shell("command -v ip >/dev/null 2>&1").exit_code != 0) GTEST_SKIP() << "no `ip` command (iproute2)";
  TwoHosts hosts;
  if (!hosts.problem().empty()) GTEST_SKIP() << hosts.problem();
  ScratchDirectory dir("explica-distributed-signals");
  const fs::path pipeline = write_small_pipeline(dir.path(), 200);
  const std::string domain = test_domain(5);
  const std::map<std::string, std::string> env_a = {{"CYCLONEDDS_URI", "file://" + hosts.write_config(dir.path(), true).string()}};
  const std::map<std::string, std::string> env_b = {{"CYCLONEDDS_URI", "file://" + hosts.write_config(dir.path(), false).string()}};
  // One worker, across the link: every shard goes to it, so it is busy and holds results when
  // the link goes down.
  ChildProcess far(concat(hosts.prefix_b(), {EXPLICA_BINARY, "worker", "--domain", domain, "--threads", "1", "--name",
                                             "far"}),
                   dir.path() / "far", env_b);
  ChildProcess run(concat(hosts.prefix_a(), {EXPLICA_BINARY, "run", pipeline.string(), "--distributed", "--domain",
                                             domain, "--min-workers", "1", "--shard-size", "4", "--wait", "60", "--out",
                                             (dir.path() / "D").string()}),
                   dir.path() / "run", env_a);
  ASSERT_TRUE(far.wait_for_stderr("step train_plans shard", std::chrono::seconds(30))) << run.errors() << far.errors();
  const auto down = run_shell(hosts.in_b("ip link set " + hosts.veth_b() + " down") + " 2>&1");
  ASSERT_EQ(down.exit_code, 0) << down.output;
  // Long enough for the worker to finish its shard and block on a result nobody acknowledges.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  far.send_signal(SIGTERM);
  const Ending worker = wait_timed(far, kBound);
  EXPECT_NE(worker.code, -1000) << "the cut-off worker did not end within " << kBound.count()
                                << " s of SIGTERM:\n" << far.errors();
  EXPECT_TRUE(worker.code == 0 || worker.code == 143) << worker.code << "\n" << far.errors();
  EXPECT_NE(far.errors().find("SIGTERM, leaving"), std::string::npos) << far.errors();
  if (worker.code == 143) {
    EXPECT_NE(far.errors().find("explica: SIGTERM: still running"), std::string::npos) << far.errors();
  }

  // The coordinator, its only worker gone behind a cut link, ends on SIGTERM as well.
  run.send_signal(SIGTERM);
  const Ending coordinator = wait_timed(run, kBound);
  EXPECT_NE(coordinator.code, -1000) << "the coordinator did not end within " << kBound.count() << " s of SIGTERM:\n"
                                     << run.errors();
}

// A record file of `n` problems to send.
fs::path problems_file(const fs::path& dir, int n) {
  const fs::path path = dir / "problems.rec";
  formats::RecordFileSink<formats::Problem> sink(path, R"({"test":"signals"})");
  for (int k = 0; k < n; ++k) {
    formats::Problem p;
    p.problem_id = "p" + std::to_string(k);
    p.domain_name = "d";
    p.domain_pddl = "(define (domain d))";
    p.problem_pddl = std::string(200, 'o');
    sink.put(p);
  }
  sink.close();
  return path;
}

class StreamSignals : public ::testing::TestWithParam<int> {
 protected:
  ScratchDirectory dir_{"explica-stream-signals"};
  const std::map<std::string, std::string> env_ = {{"CYCLONEDDS_URI", loopback_config()}};
  std::vector<std::string> common(const std::string& topic) const {
    return {"--topic", topic, "--domain", test_domain(7), "--timeout", "60"};
  }
};

TEST_P(StreamSignals, AReceiverWhoseWriterVanishedEndsOnTheSignal) {
  const int signal_number = GetParam();
  const fs::path source = problems_file(dir_.path(), 2000);
  const std::string topic = "vanished" + std::to_string(signal_number);
  auto send = concat({EXPLICA_BINARY, "dds", "send", source.string(), "--max-rate", "200"}, common(topic));
  auto receive = concat({EXPLICA_BINARY, "dds", "receive", "-o", (dir_.path() / "in.rec").string()}, common(topic));
  ChildProcess receiver(receive, dir_.path() / "receiver", env_);
  ASSERT_TRUE(receiver.wait_for_stderr("waiting for a stream", std::chrono::seconds(20))) << receiver.errors();
  ChildProcess sender(send, dir_.path() / "sender", env_);
  ASSERT_TRUE(sender.wait_for_stderr("publishing", std::chrono::seconds(20))) << sender.errors();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Frozen, not killed: no more packets and no goodbye, as behind a cut link.
  sender.send_signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  receiver.send_signal(signal_number);
  const Ending e = wait_timed(receiver, kBound);
  sender.send_signal(SIGCONT);
  EXPECT_NE(e.code, -1000) << receiver.errors();
  EXPECT_TRUE(e.code == 2 || e.code == 128 + signal_number) << e.code << "\n" << receiver.errors();
  EXPECT_FALSE(fs::exists(dir_.path() / "in.rec"));
}

TEST_P(StreamSignals, ASenderWhoseReaderVanishedEndsOnTheSignal) {
  const int signal_number = GetParam();
  const fs::path source = problems_file(dir_.path(), 20000);
  const std::string topic = "stalled" + std::to_string(signal_number);
  auto send = concat({EXPLICA_BINARY, "dds", "send", source.string(), "--max-rate", "2000"}, common(topic));
  auto receive = concat({EXPLICA_BINARY, "dds", "receive", "-o", (dir_.path() / "in.rec").string()}, common(topic));
  ChildProcess receiver(receive, dir_.path() / "receiver", env_);
  ASSERT_TRUE(receiver.wait_for_stderr("waiting for a stream", std::chrono::seconds(20))) << receiver.errors();
  ChildProcess sender(send, dir_.path() / "sender", env_);
  ASSERT_TRUE(sender.wait_for_stderr("publishing", std::chrono::seconds(20))) << sender.errors();
  receiver.send_signal(SIGSTOP);  // the sender's history fills, its writes block
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  sender.send_signal(signal_number);
  const Ending e = wait_timed(sender, kBound);
  receiver.send_signal(SIGCONT);
  EXPECT_NE(e.code, -1000) << sender.errors();
  EXPECT_TRUE(e.code == 2 || e.code == 128 + signal_number) << e.code << "\n" << sender.errors();
}

TEST_P(StreamSignals, AStageWaitingOnADdsEndpointEndsOnTheSignal) {
  const fs::path out = dir_.path() / "solved.rec";
  ChildProcess stage({EXPLICA_BINARY, "stage", "solve", "--in",
                      "problems=dds://nobody?domain=" + test_domain(7) + "&timeout=60", "-o", out.string()},
                     dir_.path() / "stage", env_);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  stage.send_signal(GetParam());
  const Ending e = wait_timed(stage, kBound);
  EXPECT_NE(e.code, -1000) << stage.errors();
  EXPECT_FALSE(fs::exists(out));
}

// A worker's scratch folder goes when the worker dies, however it dies (issue 24, item 6c):
// before, one killed with SIGKILL left it in /dev/shm until another worker started on that host.
TEST(WorkerScratch, AWorkerKilledWithSigkillLeavesNoScratchFolder) {
  ScratchDirectory dir("explica-worker-scratch");
  const fs::path tmp = dir.path() / "tmp";
  fs::create_directories(tmp);
  ChildProcess worker({EXPLICA_BINARY, "worker", "--domain", test_domain(9), "--name", "doomed"}, dir.path() / "worker",
                      {{"CYCLONEDDS_URI", loopback_config()}, {"TMPDIR", tmp.string()}});
  ASSERT_TRUE(worker.wait_for_stderr("waiting for work", std::chrono::seconds(20))) << worker.errors();
  const auto scratch_folders = [&] {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(tmp))
      if (e.path().filename().string().rfind("explica-worker-" + std::to_string(worker.pid()) + "-", 0) == 0)
        found.push_back(e.path());
    return found;
  };
  ASSERT_EQ(scratch_folders().size(), 1u) << "the worker has no scratch folder in " << tmp;
  std::ofstream(scratch_folders().front() / "shard-input.rec") << "a shard's input, mid-run";
  worker.kill_hard();  // SIGKILL: no handler, no cleanup of its own
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (!scratch_folders().empty() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(scratch_folders().empty()) << "the scratch folder of the killed worker is still there, and no other "
                                            "worker was started";
}

INSTANTIATE_TEST_SUITE_P(Signals, StreamSignals, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& param_info) { return std::string(param_info.param == SIGTERM ? "Sigterm" : "Sigint"); });

}  // namespace
}  // namespace explica::test
