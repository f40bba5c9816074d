// `explica dds send --batch-bytes/--batch-latency-ms` and `explica dds receive` as two processes
// on loopback: whatever the batching (a record per sample, odd batch sizes, latency flushes
// only), the received record file is the sent file byte for byte.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;

// Starts the explica binary with `arguments`, stdout and stderr into `log`.
pid_t start(const std::vector<std::string>& arguments, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    std::vector<char*> argv{const_cast<char*>(EXPLICA_BINARY)};
    for (const auto& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(EXPLICA_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Exit code, or -1 if it had not ended within 60 s (then it is killed).
int finish(pid_t pid) {
  for (int i = 0; i < 3000; ++i) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return -1;
}

class DdsSendBatching : public ::testing::TestWithParam<std::vector<std::string>> {
 protected:
  void SetUp() override {
    const std::string config = std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml";
    ::setenv("CYCLONEDDS_URI", config.c_str(), 1);
    dir_ = fs::temp_directory_path() / ("explica-dds-batching-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(DdsSendBatching, ReceivedFileIsTheSentFileByteForByte) {
  const fs::path sent = dir_ / "sent.rec", received = dir_ / "received.rec";
  {
    formats::RecordFileSink<formats::Problem> sink(sent, R"({"test":"dds batching"})");
    for (int i = 0; i < 1500; ++i) {
      formats::Problem p;
      p.problem_id = "p" + std::to_string(i);
      p.domain_name = "rover";
      p.problem_pddl = std::string(static_cast<std::size_t>((i * 131) % 2900), static_cast<char>('a' + i % 26));
      p.seed = static_cast<std::uint64_t>(i);
      sink.put(p);
    }
    sink.close();
  }
  const std::string domain = std::to_string(1 + std::random_device{}() % 200);
  const pid_t receiver = start({"dds", "receive", "--topic", "batching", "--domain", domain, "--timeout", "20", "-o",
                                received.string()},
                               dir_ / "receive.log");
  std::vector<std::string> send{"dds", "send", sent.string(), "--topic", "batching", "--domain", domain,
                                "--timeout", "20"};
  for (const auto& a : GetParam()) send.push_back(a);
  const pid_t sender = start(send, dir_ / "send.log");
  ASSERT_EQ(finish(sender), 0) << slurp(dir_ / "send.log");
  ASSERT_EQ(finish(receiver), 0) << slurp(dir_ / "receive.log");
  const std::string original = slurp(sent), copy = slurp(received);
  EXPECT_EQ(copy.size(), original.size());
  EXPECT_TRUE(copy == original) << "the received file differs from the sent one";
}

INSTANTIATE_TEST_SUITE_P(Batching, DdsSendBatching,
                         ::testing::Values(std::vector<std::string>{},  // the defaults: 64 KiB, 5 ms
                                           std::vector<std::string>{"--batch-latency-ms", "0"},
                                           std::vector<std::string>{"--batch-bytes", "1999"},
                                           std::vector<std::string>{"--batch-bytes", "60000000", "--batch-latency-ms",
                                                                    "1", "--max-rate", "3000"}));

}  // namespace
}  // namespace explica
