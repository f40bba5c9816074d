// Slurm's commands called as programs (see slurm_client.hpp).
#include "pipelines/slurm/slurm_client.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace explica::slurm {

ProgramResult run_program(const std::vector<std::string>& argv) {
  ProgramResult result;
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]);
    ::close(out[1]);
    throw std::runtime_error("pipe failed");
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err[1], 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  ::close(err[1]);
  if (spawned != 0) {
    ::close(out[0]);
    ::close(err[0]);
    result.status = 127;
    result.err = argv[0] + ": cannot start (" + std::string(std::strerror(spawned)) + "); is Slurm installed here?";
    return result;
  }
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  char buffer[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::map<std::string, TaskState> query_tasks(const std::vector<std::string>& job_ids) {
  std::map<std::string, TaskState> tasks;
  if (job_ids.empty()) return tasks;
  std::string list;
  for (const auto& id : job_ids) list += (list.empty() ? "" : ",") + id;
  // -O: the fields -o has no letter for (restart count, exit code); ":|" ends a field with '|'
  // and no padding.
  const ProgramResult r = run_program({"squeue", "-h", "-r", "--states=all", "-j", list, "-O",
                                       "JobArrayID:|,State:|,Reason:|,NodeList:|,RestartCnt:|,exit_code:|"});
  if (r.status != 0) {
    // Every id purged (older than MinJobAge): squeue refuses the list; each has ended.
    if (r.err.find("Invalid job id") != std::string::npos) return tasks;
    throw std::runtime_error("squeue failed (exit " + std::to_string(r.status) + "): " + r.err);
  }
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> f;
    std::size_t start = 0;
    for (;;) {
      const auto bar = line.find('|', start);
      std::string field = line.substr(start, bar - start);
      while (!field.empty() && field.back() == ' ') field.pop_back();
      f.push_back(field);
      if (bar == std::string::npos) break;
      start = bar + 1;
    }
    if (f.size() < 6 || f[0].empty()) continue;
    TaskState t{f[1], f[2], f[3], 0, ""};
    if (!f[4].empty() && f[4].find_first_not_of("0123456789") == std::string::npos && f[4].size() < 9)
      t.restarts = static_cast<unsigned>(std::stoul(f[4]));
    // squeue prints the wait status (768 for exit 3); scontrol's form is code:signal.
    if (is_final_state(t.state) && !f[5].empty() && f[5].find_first_not_of("0123456789") == std::string::npos &&
        f[5].size() < 9) {
      const unsigned long status = std::stoul(f[5]);
      t.exit_code = std::to_string(status >> 8) + ":" + std::to_string(status & 0x7f);
    }
    tasks[f[0]] = t;
  }
  return tasks;
}

bool is_final_state(const std::string& s) {
  return s == "COMPLETED" || s == "FAILED" || s == "CANCELLED" || s == "TIMEOUT" || s == "OUT_OF_MEMORY" ||
         s == "NODE_FAIL" || s == "PREEMPTED" || s == "BOOT_FAIL" || s == "DEADLINE";
}

std::map<std::string, std::string> show_job(const std::string& id) {
  std::map<std::string, std::string> fields;
  const ProgramResult r = run_program({"scontrol", "show", "job", id});
  if (r.status != 0) return fields;
  std::istringstream words(r.out);
  std::string word;
  while (words >> word) {
    const auto eq = word.find('=');
    if (eq != std::string::npos && !fields.count(word.substr(0, eq))) fields[word.substr(0, eq)] = word.substr(eq + 1);
  }
  return fields;
}

std::size_t max_array_size() {
  const ProgramResult r = run_program({"scontrol", "show", "config"});
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) break;
    const auto digits = line.find_first_of("0123456789", eq);
    if (digits == std::string::npos) break;
    const std::string n = line.substr(digits, line.find_first_not_of("0123456789", digits) - digits);
    if (n.size() < 10 && std::stoul(n) > 0) return std::stoul(n);
  }
  return 1001;
}

void cancel_jobs(const std::vector<std::string>& ids) {
  if (ids.empty()) return;
  std::vector<std::string> argv = {"scancel"};
  argv.insert(argv.end(), ids.begin(), ids.end());
  run_program(argv);
}

}  // namespace explica::slurm
