#pragma once
// Shared by the distributed_*_test.cpp files: child processes (explica workers and coordinators,
// optionally inside a network namespace), a small quickstart-like pipeline written by the test,
// and the content hashes of a run's manifest.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace explica::test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

inline bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

// A DDS domain id for this test process: derived from the pid, so two test binaries running at
// once (or a worker left by another user of the machine) do not meet.  offset: several per test.
inline std::string test_domain(int offset = 0) { return std::to_string(100 + (::getpid() * 7 + offset) % 120); }

// A child process, its stdout and stderr in files.  `argv[0]` is looked up in PATH unless it
// holds a '/'; `env` is added to the child's environment.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const fs::path& log_stem,
               const std::map<std::string, std::string>& env = {})
      : stdout_path_(log_stem.string() + ".out"), stderr_path_(log_stem.string() + ".err") {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::freopen(stdout_path_.c_str(), "w", stdout);
      std::freopen(stderr_path_.c_str(), "w", stderr);
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~ChildProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // Exit code, or -signal; -1000 if it did not end within `limit` (then it is killed).
  int wait(std::chrono::seconds limit) {
    const auto deadline = Clock::now() + limit;
    for (;;) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      if (Clock::now() >= deadline) {
        kill_hard();
        return -1000;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  void send_signal(int s) const { ::kill(pid_, s); }
  void kill_hard() {
    if (exited_) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    exited_ = true;
  }
  bool wait_for_stderr(const std::string& text, std::chrono::seconds limit) const {
    const auto deadline = Clock::now() + limit;
    while (Clock::now() < deadline) {
      if (errors().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  std::string errors() const { return slurp(stderr_path_); }

 private:
  static std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string stdout_path_, stderr_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
};

// The quickstart at small scale: every record-wise stage kind the quickstart uses (generate,
// solve, label, featurize, score) and a whole-input one (train).  `train_count` sizes the step
// a test kills a worker in (train_plans: solve).
inline fs::path write_small_pipeline(const fs::path& dir, int train_count = 120) {
  const fs::path path = dir / "small.toml";
  std::ofstream out(path);
  out << "name = \"small\"\noutput_dir = \"out\"\n"
      << "[[steps]]\nid = \"train_problems\"\nstage = \"generate\"\n"
      << "parameters = { domain = \"rover\", count = " << train_count << ", seed = 1, min_hidden = 1, max_hidden = 3 }\n"
      << "[[steps]]\nid = \"train_plans\"\nstage = \"solve\"\ninputs = { problems = \"train_problems\" }\n"
      << "parameters = { search = \"ff\" }\n"
      << "[[steps]]\nid = \"train_labeled\"\nstage = \"label\"\ninputs = { plans = \"train_plans\" }\n"
      << "parameters = { labeler = \"rover-oracle\" }\n"
      << "[[steps]]\nid = \"train_features\"\nstage = \"featurize\"\ninputs = { plans = \"train_labeled\" }\n"
      << "parameters = { templates = \"ours\", label_scheme = \"pair\" }\n"
      << "[[steps]]\nid = \"model\"\nstage = \"train\"\ninputs = { sequences = \"train_features\" }\n"
      << "parameters = { c2 = 1.0, threads = 1 }\n"
      << "[[steps]]\nid = \"test_problems\"\nstage = \"generate\"\n"
      << "parameters = { domain = \"rover\", count = 20, seed = 2, min_hidden = 1, max_hidden = 6 }\n"
      << "[[steps]]\nid = \"test_plans\"\nstage = \"solve\"\ninputs = { problems = \"test_problems\" }\n"
      << "parameters = { search = \"ff\" }\n"
      << "[[steps]]\nid = \"test_labeled\"\nstage = \"label\"\ninputs = { plans = \"test_plans\" }\n"
      << "parameters = { labeler = \"rover-oracle\" }\n"
      << "[[steps]]\nid = \"scores\"\nstage = \"score\"\ninputs = { plans = \"test_labeled\", model = \"model\" }\n";
  return path;
}

// step id -> content_hash of a run's manifest.json.
inline std::map<std::string, std::string> content_hashes(const fs::path& out_dir) {
  std::ifstream in(out_dir / "manifest.json");
  std::map<std::string, std::string> hashes;
  if (!in) return hashes;
  const auto j = nlohmann::json::parse(in);
  for (const auto& [id, entry] : j.at("steps").items()) hashes[id] = entry.at("content_hash").get<std::string>();
  return hashes;
}

inline std::string loopback_config() {
  return std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml";
}

}  // namespace explica::test
