// `explica dds send --readers 2` with one receiver killed mid-stream (issue 16, item 3): the lost
// reader costs only its own stream.  The sender names the lost process (host, pid) and goes on;
// the surviving receiver gets the whole stream, verified, instead of blaming the writer.
#include <gtest/gtest.h>

#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

TEST(DistributedSendReaders, KilledReceiverCostsOnlyItsOwnStream) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  ScratchDirectory dir("explica-send-readers");
  const fs::path source = dir.path() / "problems.rec";
  const auto made = run_explica("stage generate -p count=3000 -o " + source.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const std::string domain = test_domain(4);
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", loopback_config()}};
  auto receive = [&](const std::string& name) {
    return std::vector<std::string>{EXPLICA_BINARY, "dds", "receive", "--topic", "two", "--domain", domain,
                                    "--timeout", "20", "-o", (dir.path() / (name + ".rec")).string()};
  };
  ChildProcess doomed(receive("doomed"), dir.path() / "doomed", env);
  ChildProcess survivor(receive("survivor"), dir.path() / "survivor", env);
  ChildProcess sender({EXPLICA_BINARY, "dds", "send", source.string(), "--topic", "two", "--domain", domain,
                       "--timeout", "20", "--readers", "2", "--max-rate", "1000"},
                      dir.path() / "sender", env);
  ASSERT_TRUE(sender.wait_for_stderr("publishing", std::chrono::seconds(20))) << sender.errors();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t doomed_pid = doomed.pid();
  doomed.kill_hard();
  EXPECT_EQ(sender.wait(std::chrono::seconds(20)), 0) << sender.errors();
  EXPECT_EQ(survivor.wait(std::chrono::seconds(20)), 0) << survivor.errors();
  EXPECT_NE(sender.errors().find("lost the reader on host"), std::string::npos) << sender.errors();
  EXPECT_NE(sender.errors().find("pid " + std::to_string(doomed_pid)), std::string::npos) << sender.errors();
  const auto sent = run_explica("records stat " + source.string());
  const auto got = run_explica("records stat " + (dir.path() / "survivor.rec").string());
  ASSERT_EQ(got.exit_code, 0) << got.output;
  const auto hash_of = [](const std::string& text) {
    const auto at = text.find("content");
    return at == std::string::npos ? std::string() : text.substr(at, 48);
  };
  EXPECT_FALSE(hash_of(sent.output).empty()) << sent.output;
  EXPECT_EQ(hash_of(got.output), hash_of(sent.output)) << got.output;
  EXPECT_FALSE(fs::exists(dir.path() / "doomed.rec"));
}

}  // namespace
}  // namespace explica::test
