// `explica dds send` and `explica dds receive` as two processes on loopback: the received
// file has the sent file's content hash, and a sender killed mid-stream makes the receiver
// fail loudly and leave no file.
#include <gtest/gtest.h>
#include <signal.h>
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

#include "formats/record_file_reader.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/child_process.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A child process running the explica binary, its stdout and stderr in files.
class ExplicaProcess : public test::ChildProcess {
 public:
  ExplicaProcess(const std::vector<std::string>& arguments, const fs::path& log_stem)
      : ChildProcess(with_binary(arguments), log_stem) {}

 private:
  static std::vector<std::string> with_binary(std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), EXPLICA_BINARY);
    return arguments;
  }
};

formats::Problem make_problem(int i) {
  formats::Problem p;
  p.problem_id = "rover-" + std::to_string(i);
  p.group_id = "g" + std::to_string(i / 5);
  p.domain_name = "rover";
  p.domain_pddl = "(define (domain rover) (:requirements :strips :typing))";
  p.problem_pddl = "(define (problem p" + std::to_string(i) + ") (:domain rover) " +
                   std::string(static_cast<std::size_t>(100 + i % 400), 'o') + ")";
  p.public_goal = {"(stored l3)", "(observed l7)"};
  p.hidden_goal = {"(visited l" + std::to_string(i % 16) + ")"};
  p.seed = static_cast<std::uint64_t>(i) * 7919u;
  p.attributes = {{"max_hidden", std::to_string(1 + i % 3)}};
  return p;
}

formats::LabeledPlan make_labeled_plan(int i) {
  formats::LabeledPlan lp;
  lp.plan.plan_id = "plan-" + std::to_string(i);
  lp.plan.problem = make_problem(i);
  lp.plan.planner = "ff";
  lp.plan.status = "solved";
  for (int k = 0; k < 3 + i % 9; ++k)
    lp.plan.actions.push_back("(navigate l" + std::to_string(k) + " l" + std::to_string(k + 1) + ")");
  lp.plan.cost = static_cast<double>(lp.plan.actions.size());
  lp.labeler = "rover-oracle";
  lp.labels.push_back({{"START"}, {"COLLECT"}});
  for (std::size_t k = 0; k < lp.plan.actions.size(); ++k)
    lp.labels.push_back(k % 4 == 3 ? formats::StepLabel{} : formats::StepLabel{{"COLLECT"}, {"STORE"}});
  return lp;
}

class DdsCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string config = std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml";
    ::setenv("CYCLONEDDS_URI", config.c_str(), 1);
    // A random domain per test: parallel ctest runs (and other users of the machine) never meet.
    domain_ = std::to_string(1 + std::random_device{}() % 200);
    dir_ = fs::temp_directory_path() /
           ("explica-dds-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  template <class R, class Make>
  fs::path write_file(const std::string& name, int count, Make make) {
    const fs::path path = dir_ / name;
    formats::RecordFileSink<R> sink(path, R"({"test":"dds"})");
    for (int i = 0; i < count; ++i) sink.put(make(i));
    sink.close();
    return path;
  }

  std::vector<std::string> receive_args(const std::string& topic, const fs::path& out) const {
    return {"dds", "receive", "--topic", topic, "--domain", domain_, "--timeout", "20", "-o", out.string()};
  }
  std::vector<std::string> send_args(const fs::path& in, const std::string& topic) const {
    return {"dds", "send", in.string(), "--topic", topic, "--domain", domain_, "--timeout", "20"};
  }

  void expect_same_content(const fs::path& sent, const fs::path& received) const {
    ASSERT_TRUE(fs::exists(received));
    const auto [sent_header, sent_footer] = formats::RecordFileReader::read_header_and_footer(sent);
    const auto [got_header, got_footer] = formats::RecordFileReader::read_header_and_footer(received);
    EXPECT_EQ(got_header.record_type, sent_header.record_type);
    EXPECT_EQ(got_header.schema_hash, sent_header.schema_hash);
    EXPECT_EQ(got_header.parameters, sent_header.parameters);
    EXPECT_EQ(got_footer.record_count, sent_footer.record_count);
    EXPECT_EQ(got_footer.content_hash, sent_footer.content_hash);
    // And the received file reads back, every frame and checksum verified.
    formats::RecordFileReader reader(received);
    std::string_view payload;
    std::uint64_t n = 0;
    while (reader.next(payload)) ++n;
    EXPECT_EQ(n, sent_footer.record_count);
  }

  void send_and_receive(const fs::path& source, const std::string& topic) {
    const fs::path out = dir_ / (topic + ".received.rec");
    ExplicaProcess receiver(receive_args(topic, out), dir_ / "receiver");
    ExplicaProcess sender(send_args(source, topic), dir_ / "sender");
    const int send_code = sender.wait(std::chrono::seconds(30));
    const int receive_code = receiver.wait(std::chrono::seconds(30));
    ASSERT_EQ(send_code, 0) << sender.errors();
    ASSERT_EQ(receive_code, 0) << receiver.errors();
    EXPECT_NE(receiver.output().find("received"), std::string::npos) << receiver.output();
    expect_same_content(source, out);
  }

  std::string domain_;
  fs::path dir_;
};

TEST_F(DdsCommands, ProblemsArriveWithTheSentContentHash) {
  send_and_receive(write_file<formats::Problem>("problems.rec", 3000, make_problem), "problems");
}

TEST_F(DdsCommands, LabeledPlansArriveWithTheSentContentHash) {
  send_and_receive(write_file<formats::LabeledPlan>("labeled.rec", 2000, make_labeled_plan), "labeled_plans");
}

TEST_F(DdsCommands, KilledSenderMakesTheReceiverFailAndLeaveNoFile) {
  const fs::path source = write_file<formats::Problem>("problems.rec", 5000, make_problem);
  const fs::path out = dir_ / "partial.rec";
  ExplicaProcess receiver(receive_args("doomed", out), dir_ / "receiver");
  auto arguments = send_args(source, "doomed");
  arguments.insert(arguments.end(), {"--max-rate", "1000"});  // 5 s of stream: killed well inside it
  ExplicaProcess sender(arguments, dir_ / "sender");
  ASSERT_TRUE(sender.wait_for_stderr("publishing", std::chrono::seconds(20))) << sender.errors();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  sender.kill_hard();
  // The loopback config's lease is 3 s: the receiver must notice well within this.
  const int code = receiver.wait(std::chrono::seconds(15));
  EXPECT_EQ(code, 2) << receiver.errors();
  EXPECT_NE(receiver.errors().find("vanished after"), std::string::npos) << receiver.errors();
  EXPECT_NE(receiver.errors().find("without an end marker"), std::string::npos) << receiver.errors();
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find("partial"), std::string::npos) << "left behind: " << entry.path();
}

TEST_F(DdsCommands, KilledReceiverMakesTheSenderFail) {
  const fs::path source = write_file<formats::Problem>("problems.rec", 4000, make_problem);
  ExplicaProcess receiver(receive_args("deaf", dir_ / "deaf.rec"), dir_ / "receiver");
  auto arguments = send_args(source, "deaf");
  arguments.insert(arguments.end(), {"--max-rate", "1000"});
  ExplicaProcess sender(arguments, dir_ / "sender");
  ASSERT_TRUE(sender.wait_for_stderr("publishing", std::chrono::seconds(20))) << sender.errors();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  receiver.kill_hard();
  EXPECT_EQ(sender.wait(std::chrono::seconds(15)), 2) << sender.errors();
  EXPECT_NE(sender.errors().find("a reader vanished"), std::string::npos) << sender.errors();
}

TEST_F(DdsCommands, SenderWithoutReceiverFailsAfterItsTimeout) {
  const fs::path source = write_file<formats::Problem>("problems.rec", 10, make_problem);
  auto arguments = send_args(source, "nobody");
  arguments.back() = "0.5";
  ExplicaProcess sender(arguments, dir_ / "sender");
  EXPECT_EQ(sender.wait(std::chrono::seconds(15)), 2);
  EXPECT_NE(sender.errors().find("0 of 1 readers matched"), std::string::npos) << sender.errors();
}

TEST_F(DdsCommands, ReceiverWithoutSenderFailsAfterItsTimeoutAndLeavesNoFile) {
  const fs::path out = dir_ / "never.rec";
  auto arguments = receive_args("silence", out);
  arguments[7] = "0.5";
  ExplicaProcess receiver(arguments, dir_ / "receiver");
  EXPECT_EQ(receiver.wait(std::chrono::seconds(15)), 2);
  EXPECT_NE(receiver.errors().find("no stream header"), std::string::npos) << receiver.errors();
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DdsCommands, SigtermStopsAWaitingReceiverCleanly) {
  const fs::path out = dir_ / "stopped.rec";
  ExplicaProcess receiver(receive_args("stopped", out), dir_ / "receiver");
  // A fixed sleep raced the handler's installation under the sanitizers' slower start-up.
  ASSERT_TRUE(receiver.wait_for_stderr("waiting for a stream", std::chrono::seconds(20))) << receiver.errors();
  receiver.send_signal(SIGTERM);  // not SIGKILL: the point is the handler
  EXPECT_EQ(receiver.wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(receiver.errors().find("interrupted by SIGTERM"), std::string::npos) << receiver.errors();
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace explica
