#pragma once
// A child process for the tests that start explica workers, coordinators, DDS senders and
// receivers or ddsperf: fork + exec (argv[0] looked up in PATH unless it holds a '/'), extra
// environment, stdout and stderr in files (two, or one combined log), waits with a time limit,
// signals.  A process still running when its ChildProcess goes away is killed (SIGKILL), so a
// failed assertion never leaves workers behind.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace explica::test {

class ChildProcess {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Output {
    separate,  // LOG_STEM.out and LOG_STEM.err
    combined,  // both in the file LOG_STEM itself
  };

  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log_stem,
               const std::map<std::string, std::string>& env = {}, Output output = Output::separate)
      : stdout_path_(output == Output::combined ? log_stem.string() : log_stem.string() + ".out"),
        stderr_path_(output == Output::combined ? log_stem.string() : log_stem.string() + ".err") {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::freopen(stdout_path_.c_str(), "w", stdout);
      if (output == Output::combined) ::dup2(::fileno(stdout), 2);
      else std::freopen(stderr_path_.c_str(), "w", stderr);
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~ChildProcess() { kill_hard(); }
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
    if (pid_ <= 0 || exited_) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    exited_ = true;
  }
  bool wait_for_stderr(const std::string& text, std::chrono::seconds limit) const {
    const auto deadline = Clock::now() + limit;
    while (Clock::now() < deadline) {
      if (errors().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  std::string output() const { return slurp(stdout_path_); }
  std::string errors() const { return slurp(stderr_path_); }

 private:
  static std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::string stdout_path_, stderr_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
};

}  // namespace explica::test
