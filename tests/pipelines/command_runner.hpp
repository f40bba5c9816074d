#pragma once
// Runs the explica binary (or any shell command) as a user would, capturing exit code and output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace explica::test {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// `command` goes to /bin/sh as it is; output is its standard output.
inline CommandResult run_shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// stdout and stderr of `explica ARGUMENTS` together.
inline CommandResult run_explica(const std::string& arguments) {
  return run_shell(std::string(EXPLICA_BINARY) + " " + arguments + " 2>&1");
}

// Only the standard output of a command (its diagnostics discarded).
inline std::string shell_stdout(const std::string& command) { return run_shell(command + " 2>/dev/null").output; }

}  // namespace explica::test
