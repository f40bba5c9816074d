// DDS Security on loopback (issue 13): the guarantees a user relies on when `--secure` is on.
// Every key folder is made by the test itself with `explica dds keys` in a scratch folder (no
// private key is ever committed).  Each test has its own DDS domain id (215..239), and the
// pipelines tests never run at the same time (RESOURCE_LOCK explica_dds); the distributed-run
// tests use 209..214.
//   - a participant without a certificate of the identity CA (plain `explica dds receive`, one
//     of another key folder, plain `ddsperf`) receives no sample of a secure stream
//   - an identity without permission for a topic is refused; the coordinator/worker split holds
//   - an expired identity is refused (before it starts, by Cyclone itself, and mid-stream when
//     it expires), a revoked one too (even holding an old copy of its folder)
//   - a capture of loopback during a secure run holds none of a record's bytes; of an insecure
//     run it does
//   - a missing, unreadable or wrong-CA key file gets a message naming it
//   - distributed runs: a secure coordinator's work reaches only secure workers of its key
//     folder (not a plain `explica worker`, not a revoked one), with the local run's bytes; a
//     worker identity cannot coordinate and a peer identity cannot work
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "formats/record_file_reader.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/dds_topics.hpp"
#include "pipelines/security/key_material.hpp"
#include "pipelines/security/secure_participant.hpp"
#include "tests/child_process.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

// A child process (explica or any program), stdout and stderr together in one log; environment
// as NAME=VALUE strings.
class Child : public test::ChildProcess {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& log, const std::vector<std::string>& environment = {})
      : ChildProcess(argv, log, as_map(environment), Output::combined) {}

 private:
  static std::map<std::string, std::string> as_map(const std::vector<std::string>& environment) {
    std::map<std::string, std::string> env;
    for (const auto& e : environment) {
      const auto eq = e.find('=');
      env[e.substr(0, eq)] = eq == std::string::npos ? "" : e.substr(eq + 1);
    }
    return env;
  }
};

// A Problem whose PDDL holds `marker`: the bytes the capture test looks for.
formats::Problem marked_problem(int i, const std::string& marker) {
  formats::Problem p;
  p.problem_id = "secret-" + std::to_string(i);
  p.group_id = "g";
  p.domain_name = "rover";
  p.domain_pddl = "(define (domain rover))";
  p.problem_pddl = "(define (problem p) (:domain rover) ; " + marker + ")";
  p.public_goal = {"(stored l3)"};
  p.hidden_goal = {"(visited l1)"};
  p.seed = static_cast<std::uint64_t>(i);
  return p;
}

class DdsSecurity : public ::testing::Test {
 protected:
  void SetUp() override {
    loopback_config_ = std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml";
    ::setenv("CYCLONEDDS_URI", loopback_config_.c_str(), 1);
    dir_ = fs::temp_directory_path() / ("explica-dds-security-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    keys_ = dir_ / "keys";
    const auto made = test::run_explica("dds keys init " + keys_.string() +
                                        " --hosts alpha,beta,coordinator,worker1");
    ASSERT_EQ(made.exit_code, 0) << made.output;
    source_ = dir_ / "problems.rec";
    formats::RecordFileSink<formats::Problem> sink(source_, R"({"test":"dds-security"})");
    for (int i = 0; i < 40; ++i) sink.put(marked_problem(i, marker_));
    sink.close();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> send_args(const std::string& topic, int domain, int timeout, const fs::path& secure) const {
    std::vector<std::string> a{EXPLICA_BINARY, "dds",        "send",   source_.string(), "--topic", topic,
                               "--domain",     std::to_string(domain), "--timeout", std::to_string(timeout)};
    if (!secure.empty()) a.insert(a.end(), {"--secure", secure.string()});
    return a;
  }
  std::vector<std::string> receive_args(const std::string& topic, int domain, int timeout, const fs::path& out,
                                        const fs::path& secure) const {
    std::vector<std::string> a{EXPLICA_BINARY, "dds", "receive", "--topic", topic, "--domain", std::to_string(domain),
                               "--timeout", std::to_string(timeout), "-o", out.string()};
    if (!secure.empty()) a.insert(a.end(), {"--secure", secure.string()});
    return a;
  }

  // A secure sender and a receiver (secure with `receiver_identity`, or plain when empty);
  // returns the receiver's exit code and leaves its output in `receiver_log`.
  int run_pair(const std::string& topic, int domain, const fs::path& sender_identity,
               const fs::path& receiver_identity, const fs::path& out, std::string* receiver_log = nullptr,
               int timeout = 4) {
    Child receiver(receive_args(topic, domain, timeout, out, receiver_identity), dir_ / (topic + ".receiver.log"));
    Child sender(send_args(topic, domain, timeout, sender_identity), dir_ / (topic + ".sender.log"));
    sender.wait(std::chrono::seconds(timeout + 20));
    const int code = receiver.wait(std::chrono::seconds(timeout + 20));
    if (receiver_log) *receiver_log = receiver.output();
    return code;
  }

  fs::path identity(const std::string& name) const { return keys_ / name; }

  const std::string marker_ = "EXPLICA-KNOWN-RECORD-BYTES-5e2c91d4a7f0";
  std::string loopback_config_;
  fs::path dir_, keys_, source_;
};

TEST_F(DdsSecurity, KeysInitMakesCheckedIdentitiesWithPrivateKeysReadableOnlyByTheOwner) {
  for (const char* name : {"alpha", "beta", "coordinator", "worker1"}) {
    const auto identity = security::load_secure_identity(keys_ / name, std::time(nullptr));
    EXPECT_NE(identity.subject.find(std::string("CN=") + name), std::string::npos);
    const auto mode = fs::status(keys_ / name / "identity.key").permissions();
    EXPECT_EQ(mode & (fs::perms::group_all | fs::perms::others_all), fs::perms::none) << name;
  }
  // Roles are in the subject, so the permissions document can tell them apart.
  EXPECT_NE(security::load_secure_identity(keys_ / "coordinator", std::time(nullptr)).subject.find("OU=coordinator"),
            std::string::npos);
  EXPECT_NE(security::load_secure_identity(keys_ / "worker1", std::time(nullptr)).subject.find("OU=worker"),
            std::string::npos);
  // Never over an existing key folder; never a second identity of one name.
  const auto again = test::run_explica("dds keys init " + keys_.string() + " --hosts alpha");
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("not overwriting"), std::string::npos) << again.output;
  const auto twice = test::run_explica("dds keys add " + keys_.string() + " alpha");
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  const auto added = test::run_explica("dds keys add " + keys_.string() + " gamma");
  ASSERT_EQ(added.exit_code, 0) << added.output;
  EXPECT_NO_THROW(security::load_secure_identity(keys_ / "gamma", std::time(nullptr)));
}

TEST_F(DdsSecurity, SecureStreamArrivesWithTheSentContentHash) {
  const fs::path out = dir_ / "got.rec";
  std::string log;
  ASSERT_EQ(run_pair("secure_problems", 215, identity("alpha"), identity("beta"), out, &log, 20), 0) << log;
  const auto [sent_header, sent_footer] = formats::RecordFileReader::read_header_and_footer(source_);
  const auto [got_header, got_footer] = formats::RecordFileReader::read_header_and_footer(out);
  EXPECT_EQ(got_footer.record_count, sent_footer.record_count);
  EXPECT_EQ(got_footer.content_hash, sent_footer.content_hash);
}

TEST_F(DdsSecurity, ParticipantWithoutAnIdentityOfTheCaReceivesNoSample) {
  // A plain receiver on the same domain and topic.
  std::string log;
  const fs::path plain = dir_ / "plain.rec";
  EXPECT_EQ(run_pair("guarded", 216, identity("alpha"), "", plain, &log), 2) << log;
  EXPECT_NE(log.find("no stream header"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(plain));
  // A receiver with a valid identity of another key folder (another identity CA).
  const auto other = test::run_explica("dds keys init " + (dir_ / "other").string() + " --hosts beta");
  ASSERT_EQ(other.exit_code, 0) << other.output;
  const fs::path foreign = dir_ / "foreign.rec";
  EXPECT_EQ(run_pair("guarded", 217, identity("alpha"), dir_ / "other" / "beta", foreign, &log), 2) << log;
  EXPECT_FALSE(fs::exists(foreign));
}

TEST_F(DdsSecurity, PlainDdsperfReceivesNoSampleOfASecureDdsperf) {
  if (test::run_shell("command -v ddsperf >/dev/null 2>&1").exit_code != 0) GTEST_SKIP() << "ddsperf is not installed";
  // Cyclone's own tool with the identity folders' Cyclone configs (cyclonedds-security.xml).
  const auto uri = [&](const std::string& name) {
    return "CYCLONEDDS_URI=" + loopback_config_ +
           (name.empty() ? "" : ",file://" + (identity(name) / "cyclonedds-security.xml").string());
  };
  Child publisher({"ddsperf", "-D", "6", "-i", "218", "pub", "200Hz"}, dir_ / "pub.log", {uri("alpha")});
  Child plain({"ddsperf", "-D", "4", "-i", "218", "-Qsamples:1", "sub"}, dir_ / "plain.log", {uri("")});
  Child secure({"ddsperf", "-D", "4", "-i", "218", "-Qsamples:1", "sub"}, dir_ / "secure.log", {uri("beta")});
  const int plain_code = plain.wait(20s);
  const int secure_code = secure.wait(20s);
  publisher.wait(20s);
  // The secure subscriber proves samples were flowing; the plain one got none of them.
  // ddsperf ends with status 1 when some participant it discovered did not match its endpoints:
  // now and then the secure subscriber discovers the plain one (which can never match it), and
  // says "error: vm:PID failed to match ...".  That error is the point of the test, not a failure
  // of it, so the secure side is judged by the samples it received and by having no other error.
  const std::string secure_log = secure.output();
  std::size_t received = 0;
  for (auto pos = secure_log.find(" total "); pos != std::string::npos; pos = secure_log.find(" total ", pos + 1))
    received = std::max<std::size_t>(received, std::strtoull(secure_log.c_str() + pos + 7, nullptr, 10));
  EXPECT_GT(received, 0u) << secure_log;
  if (secure_code != 0) {
    std::istringstream lines(secure_log);
    for (std::string line; std::getline(lines, line);)
      if (line.find("error") != std::string::npos) {
        EXPECT_NE(line.find("failed to match"), std::string::npos) << "exit " << secure_code << ":\n" << secure_log;
      }
  }
  EXPECT_NE(plain_code, 0) << plain.output();
  EXPECT_EQ(plain.output().find("total"), std::string::npos) << plain.output();
}

TEST_F(DdsSecurity, IdentityWithoutPermissionForTheTopicIsRefused) {
  // Only the coordinator hands out work: a worker and a peer may not publish on explica_work*.
  for (const char* name : {"worker1", "alpha"}) {
    const auto refused = test::run_explica("dds send " + source_.string() +
                                           " --topic explica_work --domain 219 --timeout 2 --secure " +
                                           identity(name).string());
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    EXPECT_NE(refused.output.find("was refused"), std::string::npos) << refused.output;
    EXPECT_NE(refused.output.find("explica_work"), std::string::npos) << refused.output;
  }
  // A peer may not even read work or results.
  const auto peer_work = test::run_explica("dds receive --topic explica_work --domain 219 --timeout 2 -o " +
                                           (dir_ / "w.rec").string() + " --secure " + identity("beta").string());
  EXPECT_EQ(peer_work.exit_code, 2) << peer_work.output;
  EXPECT_NE(peer_work.output.find("was refused"), std::string::npos) << peer_work.output;
  const auto peer = test::run_explica("dds receive --topic explica_result --domain 219 --timeout 2 -o " +
                                      (dir_ / "r.rec").string() + " --secure " + identity("beta").string());
  EXPECT_EQ(peer.exit_code, 2) << peer.output;
  EXPECT_NE(peer.output.find("was refused"), std::string::npos) << peer.output;
  // The coordinator hands out work, a worker takes it.
  std::string log;
  EXPECT_EQ(run_pair("explica_work", 220, identity("coordinator"), identity("worker1"), dir_ / "work.rec", &log, 20),
            0)
      << log;
}

TEST_F(DdsSecurity, ExpiredIdentityIsRefusedByExplicaAndByCyclone) {
  const auto made = test::run_explica("dds keys add " + keys_.string() + " old --expires 2024-06-01");
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const auto refused = test::run_explica("dds send " + source_.string() +
                                         " --topic t --domain 221 --timeout 2 --secure " + identity("old").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("expired on 2024-06-01"), std::string::npos) << refused.output;
  // Past explica's own check (a valid identity's settings with the expired certificate and
  // key), Cyclone's authentication plugin refuses the participant too.
  auto properties = security::load_secure_identity(identity("beta"), std::time(nullptr)).properties;
  for (auto& [name, value] : properties) {
    if (name == "dds.sec.auth.identity_certificate") value = "file:" + (identity("old") / "identity.pem").string();
    if (name == "dds.sec.auth.private_key") value = "file:" + (identity("old") / "identity.key").string();
  }
  EXPECT_THROW(dds::Participant(221, properties), dds::DdsTransportError);
}

TEST_F(DdsSecurity, IdentityThatExpiresMidStreamIsDropped) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  const std::time_t soon = std::time(nullptr) + 4;
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&soon));
  ASSERT_EQ(test::run_explica("dds keys add " + keys_.string() + " brief --expires " + text).exit_code, 0);
  const fs::path out = dir_ / "brief.rec";
  Child receiver(receive_args("brief", 222, 20, out, identity("beta")), dir_ / "brief.receiver.log");
  auto sender_args = send_args("brief", 222, 20, identity("brief"));
  sender_args.insert(sender_args.end(), {"--max-rate", "4"});  // 40 records: 10 s, past the expiry
  Child sender(sender_args, dir_ / "brief.sender.log");
  const int code = receiver.wait(40s);
  sender.wait(40s);
  EXPECT_EQ(code, 2) << receiver.output();
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DdsSecurity, RevokedIdentityIsRefusedEvenWithAnOldCopyOfItsFolder) {
  // Cyclone 0.10.2's authentication plugin checks the CRL (org.eclipse.cyclonedds.sec.auth.crl).
  const fs::path stolen = dir_ / "stolen-alpha";
  fs::copy(identity("alpha"), stolen);
  const auto revoked = test::run_explica("dds keys revoke " + keys_.string() + " alpha");
  ASSERT_EQ(revoked.exit_code, 0) << revoked.output;
  const auto refused = test::run_explica("dds send " + source_.string() +
                                         " --topic t --domain 223 --timeout 2 --secure " + identity("alpha").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("revoked"), std::string::npos) << refused.output;
  // The old copy (no CRL entry, still in its permissions document) starts, but beta, holding
  // the new CRL, refuses the handshake: no sample arrives.
  std::string log;
  const fs::path out = dir_ / "stolen.rec";
  EXPECT_EQ(run_pair("t", 224, stolen, identity("beta"), out, &log), 2) << log;
  EXPECT_NE(log.find("certificate revoked"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DdsSecurity, MissingUnreadableOrWrongCaKeyFilesAreNamed) {
  const auto other = test::run_explica("dds keys init " + (dir_ / "other").string() + " --hosts alpha");
  ASSERT_EQ(other.exit_code, 0) << other.output;
  const auto try_send = [&](const fs::path& folder) {
    return test::run_explica("dds send " + source_.string() + " --topic t --domain 225 --timeout 1 --secure " +
                             folder.string());
  };
  const auto broken = [&](const std::string& name) {
    const fs::path folder = dir_ / name;
    fs::copy(identity("beta"), folder);
    return folder;
  };
  {
    const fs::path f = broken("missing");
    fs::remove(f / "identity.key");
    const auto r = try_send(f);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("private key " + (f / "identity.key").string() + " is missing"), std::string::npos)
        << r.output;
  }
  {
    const fs::path f = broken("unreadable");
    fs::remove(f / "identity.pem");
    fs::create_directory(f / "identity.pem");  // unreadable even to root
    const auto r = try_send(f);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find((f / "identity.pem").string() + " is unreadable"), std::string::npos) << r.output;
  }
  {
    const fs::path f = broken("wrong-ca");
    fs::copy_file(dir_ / "other" / "identity_ca.pem", f / "identity_ca.pem", fs::copy_options::overwrite_existing);
    const auto r = try_send(f);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("was not issued by the identity CA"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("wrong CA"), std::string::npos) << r.output;
  }
  {
    const fs::path f = broken("foreign-permissions");
    fs::copy_file(dir_ / "other" / "permissions.p7s", f / "permissions.p7s", fs::copy_options::overwrite_existing);
    const auto r = try_send(f);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("is not signed by the permissions CA"), std::string::npos) << r.output;
  }
  {
    const fs::path f = broken("foreign-key");
    fs::copy_file(dir_ / "other" / "alpha" / "identity.key", f / "identity.key", fs::copy_options::overwrite_existing);
    const auto r = try_send(f);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("is not the key of identity certificate"), std::string::npos) << r.output;
  }
  const auto whole = try_send(keys_);
  EXPECT_EQ(whole.exit_code, 2);
  EXPECT_NE(whole.output.find("pass one identity's folder"), std::string::npos) << whole.output;
}

// Every frame seen on `lo` while it runs (a raw AF_PACKET socket: root only).
class LoopbackCapture {
 public:
  LoopbackCapture() {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    int size = 32 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    sockaddr_ll address{};
    address.sll_family = AF_PACKET;
    address.sll_protocol = htons(ETH_P_ALL);
    address.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    thread_ = std::thread([this] {
      std::vector<char> frame(1 << 16);
      while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        const ssize_t n = ::recv(fd_, frame.data(), frame.size(), 0);
        if (n > 0) bytes_.append(frame.data(), static_cast<std::size_t>(n));
      }
    });
  }
  ~LoopbackCapture() { stop(); }
  bool ok() const { return fd_ >= 0; }
  const std::string& stop() {
    if (thread_.joinable()) {
      std::this_thread::sleep_for(200ms);  // the last frames
      stop_ = true;
      thread_.join();
    }
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return bytes_;
  }

 private:
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string bytes_;
};

TEST_F(DdsSecurity, CaptureOfASecureRunHoldsNoRecordBytesWhileAnInsecureOneDoes) {
  std::string secure_bytes, plain_bytes;
  {
    LoopbackCapture capture;
    if (!capture.ok())
      GTEST_SKIP() << "a raw AF_PACKET socket on lo needs root (CAP_NET_RAW): " << std::strerror(errno);
    std::string log;
    ASSERT_EQ(run_pair("captured", 226, identity("alpha"), identity("beta"), dir_ / "secure.rec", &log, 20), 0) << log;
    secure_bytes = capture.stop();
  }
  {
    LoopbackCapture capture;
    std::string log;
    ASSERT_EQ(run_pair("captured", 227, "", "", dir_ / "plain.rec", &log, 20), 0) << log;
    plain_bytes = capture.stop();
  }
  // Both captures saw the DDS traffic (RTPS messages)...
  EXPECT_NE(secure_bytes.find("RTPS"), std::string::npos);
  EXPECT_NE(plain_bytes.find("RTPS"), std::string::npos);
  // ...but only the insecure run shows the records' bytes (nor their ids).
  EXPECT_NE(plain_bytes.find(marker_), std::string::npos);
  EXPECT_EQ(secure_bytes.find(marker_), std::string::npos);
  EXPECT_EQ(secure_bytes.find("secret-17"), std::string::npos);
  // Nor the topic name: discovery is encrypted too.
  EXPECT_NE(plain_bytes.find("captured"), std::string::npos);
  EXPECT_EQ(secure_bytes.find("captured"), std::string::npos);
}

TEST_F(DdsSecurity, SecureStageFeedsOnlyASecureReceiver) {
  const fs::path out = dir_ / "generated.rec";
  Child receiver(receive_args("generated", 228, 20, out, identity("beta")), dir_ / "gen.receiver.log");
  Child stage({EXPLICA_BINARY, "stage", "generate", "-o", "dds://generated?domain=228&timeout=20", "-p", "count=5",
               "--secure", identity("alpha").string()},
              dir_ / "gen.stage.log");
  EXPECT_EQ(stage.wait(40s), 0) << stage.output();
  EXPECT_EQ(receiver.wait(40s), 0) << receiver.output();
  EXPECT_EQ(formats::RecordFileReader::read_header_and_footer(out).second.record_count, 5u);
  // The same stage, with a plain receiver: nothing arrives, the stage fails (no reader matched).
  const fs::path plain = dir_ / "plain.rec";
  Child plain_receiver(receive_args("generated", 229, 3, plain, ""), dir_ / "plain.receiver.log");
  Child lonely({EXPLICA_BINARY, "stage", "generate", "-o", "dds://generated?domain=229&timeout=3", "-p", "count=5",
                "--secure", identity("alpha").string()},
               dir_ / "plain.stage.log");
  EXPECT_EQ(lonely.wait(30s), 2) << lonely.output();
  EXPECT_EQ(plain_receiver.wait(30s), 2) << plain_receiver.output();
  EXPECT_FALSE(fs::exists(plain));
}

// Distributed runs (`explica run --distributed`, `explica worker`) under --secure.
class SecureDistributedRun : public DdsSecurity {
 protected:
  void SetUp() override {
    DdsSecurity::SetUp();
    pipeline_ = dir_ / "tiny.toml";
    std::ofstream(pipeline_) << R"(name = "tiny"
description = "two record-wise steps for the DDS Security tests"
output_dir = "out/tiny"

[[steps]]
id = "problems"
stage = "generate"
parameters = { domain = "rover", count = 6, seed = 1 }

[[steps]]
id = "plans"
stage = "solve"
inputs = { problems = "problems" }
parameters = { search = "ff" }
)";
  }
  std::vector<std::string> worker(int domain, const fs::path& secure) const {
    std::vector<std::string> a{EXPLICA_BINARY, "worker", "--domain", std::to_string(domain)};
    if (!secure.empty()) a.insert(a.end(), {"--secure", secure.string()});
    return a;
  }
  test::CommandResult coordinate(int domain, const fs::path& out, const fs::path& secure, int wait) const {
    return test::run_explica("run " + pipeline_.string() + " --out " + out.string() + " --distributed --domain " +
                             std::to_string(domain) + " --wait " + std::to_string(wait) +
                             (secure.empty() ? "" : " --secure " + secure.string()));
  }
  fs::path pipeline_;
};

TEST_F(SecureDistributedRun, SecureWorkersGetTheWorkAndTheOutputIsTheLocalRunsBytes) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  const auto local = test::run_explica("run " + pipeline_.string() + " --out " + (dir_ / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.output;
  // Bytes of a record the run carries (a problem's PDDL, sent to a worker to solve).
  formats::RecordFileSource<formats::Problem> problems(dir_ / "local" / "problems.rec");
  formats::Problem first;
  ASSERT_TRUE(problems.next(first));
  const std::string known = first.problem_pddl.substr(first.problem_pddl.size() / 2, 40);
  // A secure run (captured on lo when permitted), then a plain one for comparison.
  std::string secure_bytes, plain_bytes;
  bool captured = false;
  {
    LoopbackCapture capture;
    captured = capture.ok();
    Child worker_process(worker(209, identity("worker1")), dir_ / "worker.log");
    const auto run = coordinate(209, dir_ / "secure", identity("coordinator"), 20);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    secure_bytes = capture.stop();
  }
  const auto hash = [](const fs::path& file) {
    return formats::RecordFileReader::read_header_and_footer(file).second.content_hash;
  };
  EXPECT_EQ(hash(dir_ / "secure" / "plans.rec"), hash(dir_ / "local" / "plans.rec"));
  if (!captured) GTEST_SKIP() << "no capture: a raw AF_PACKET socket on lo needs root (CAP_NET_RAW)";
  {
    LoopbackCapture capture;
    Child worker_process(worker(213, ""), dir_ / "plain-worker.log");
    const auto run = coordinate(213, dir_ / "plain", "", 20);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    plain_bytes = capture.stop();
  }
  EXPECT_NE(plain_bytes.find(known), std::string::npos) << known;
  EXPECT_EQ(secure_bytes.find(known), std::string::npos) << known;
  // (The topic names do show in the secure capture: the permissions document, which names the
  // work and result topic patterns, travels in clear in the authentication handshake, as the
  // DDS Security spec has it; it is signed, not secret.)
}

TEST_F(SecureDistributedRun, PlainAndRevokedWorkersGetNoWork) {
  // A plain worker beside a secure coordinator: the coordinator sees no worker, the worker no
  // coordinator.
  {
    Child plain(worker(210, ""), dir_ / "plain-worker.log");
    const auto run = coordinate(210, dir_ / "out-plain", identity("coordinator"), 4);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("0 of 1 worker(s)"), std::string::npos) << run.output;
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(plain.output().find("found coordinator"), std::string::npos) << plain.output();
  }
  // A worker revoked after it took a copy of its folder: it starts (its copy predates the CRL
  // entry), but the coordinator, holding the new CRL, never lets it in.
  const fs::path stolen = dir_ / "stolen-worker1";
  fs::copy(identity("worker1"), stolen);
  ASSERT_EQ(test::run_explica("dds keys revoke " + keys_.string() + " worker1").exit_code, 0);
  Child revoked(worker(211, stolen), dir_ / "revoked-worker.log");
  const auto run = coordinate(211, dir_ / "out-revoked", identity("coordinator"), 4);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("0 of 1 worker(s)"), std::string::npos) << run.output;
  EXPECT_EQ(revoked.output().find("found coordinator"), std::string::npos) << revoked.output();
  // And the revoked folder itself (with the new CRL) does not start at all.
  const auto refused = test::run_explica("worker --domain 211 --secure " + identity("worker1").string());
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("revoked"), std::string::npos) << refused.output;
}

TEST_F(SecureDistributedRun, RolesAreKeptApartAndAnExpiredWorkerIsRefused) {
  const auto peer_as_worker = test::run_explica("worker --domain 212 --secure " + identity("alpha").string());
  EXPECT_EQ(peer_as_worker.exit_code, 2) << peer_as_worker.output;
  EXPECT_NE(peer_as_worker.output.find("may not act as a worker"), std::string::npos) << peer_as_worker.output;
  const auto worker_as_coordinator = coordinate(212, dir_ / "out", identity("worker1"), 2);
  EXPECT_EQ(worker_as_coordinator.exit_code, 2) << worker_as_coordinator.output;
  EXPECT_NE(worker_as_coordinator.output.find("may not act as a coordinator"), std::string::npos)
      << worker_as_coordinator.output;
  ASSERT_EQ(test::run_explica("dds keys add " + keys_.string() + " worker-old --expires 2025-03-01").exit_code, 0);
  const auto expired = test::run_explica("worker --domain 212 --secure " + identity("worker-old").string());
  EXPECT_EQ(expired.exit_code, 2) << expired.output;
  EXPECT_NE(expired.output.find("expired on 2025-03-01"), std::string::npos) << expired.output;
  // --secure without --distributed is bad usage (a local run opens no DDS participant).
  const auto local_secure =
      test::run_explica("run " + pipeline_.string() + " --secure " + identity("coordinator").string());
  EXPECT_EQ(local_secure.exit_code, 2) << local_secure.output;
}

}  // namespace
}  // namespace explica
