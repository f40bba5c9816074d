#pragma once
// Each commands/*.cpp file installs its subcommands into the one `explica` binary through a
// static CommandRegistration, so adding a command touches no shared file.
// The exit codes and InputError are pipelines/errors/errors.hpp's (the bottom of the house).
#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>

#include "pipelines/catalog/environment.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::cli {

// A subcommand's action returns its exit code.
using CommandAction = std::function<int()>;

struct CommandContext {
  CLI::App& app;
  // Call from a subcommand's callback: records the exit code main returns.
  void finish_with(int code) { *exit_code = code; }
  int* exit_code;
};

using CommandInstaller = std::function<void(CLI::App& app, int& exit_code)>;

class CommandRegistration {
 public:
  // `order` sorts the subcommands in --help (records 10, plan 20, crf 30, stages 40, run 50).
  CommandRegistration(int order, CommandInstaller installer);
};

void install_all_commands(CLI::App& app, int& exit_code);

// After a failed parse: when the first word CLI11 could not place stands where a command of
// `app` (or of the group command the user chose, like `labels`) belongs, the message
// "unknown command 'WORD' (commands: ...)"; else empty.
std::string unknown_command_message(const CLI::App& app);

// Helper for the usual case: a subcommand whose callback runs `action` and keeps its exit code.
// The environment variables explica reads are checked first, as flags are (catalog/environment.hpp).
inline void on_run(CLI::App* sub, int& exit_code, CommandAction action) {
  sub->callback([&exit_code, action = std::move(action)] {
    pipelines::check_environment();
    exit_code = action();
  });
}

}  // namespace explica::cli
