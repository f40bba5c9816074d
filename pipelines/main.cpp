// explica: one command, one subcommand per job.  See command_registry.hpp for the exit codes.
// Built twice (pipelines/CMakeLists.txt): explica-full with every command, and the planning
// front `explica` with plan, validate and explain alone, which hands any other command to
// explica-full beside it (run_full_binary), so that planning loads no runner, DDS or SuiteSparse.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "formats/binary_codec.hpp"
#include "formats/record_file_format.hpp"
#include "pipelines/commands/command_registry.hpp"

#ifdef EXPLICA_PLANNING_FRONT
namespace {

// The commands the front runs itself: those it installed (plan_commands.cpp's).  Anything else
// (another command, --help, --version, none) is explica-full's, which prints the whole list.
bool front_runs(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->check_name(argv[1])) return true;
  return false;
}

// execv explica-full, the file beside this one, with the same arguments; returns only on failure.
int run_full_binary(char** argv) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    fmt::print(stderr, "explica: cannot find this program's own file (/proc/self/exe: {})\n", error.message());
    return explica::cli::kExitBadInput;
  }
  const std::string full = (self.parent_path() / "explica-full").string();
  ::execv(full.c_str(), argv);
  fmt::print(stderr, "explica: the commands other than plan, validate and explain are in {}, which cannot be run: {}\n",
             full, std::strerror(errno));
  return explica::cli::kExitBadInput;
}

}  // namespace
#endif

int main(int argc, char** argv) {
  using namespace explica;
  CLI::App app{
      "explica: make robot task plans explicable and predictable (Zhang et al., ICRA 2017).\n"
      "Exit codes: 0 ok, 1 negative answer (invalid plan, unsolvable, failed check), 2 bad usage or bad input.",
      "explica"};
  app.require_subcommand(1);
  app.set_version_flag("--version", EXPLICA_VERSION_TEXT);
  int exit_code = cli::kExitOk;
  cli::install_all_commands(app, exit_code);
#ifdef EXPLICA_PLANNING_FRONT
  if (!front_runs(app, argc, argv)) return run_full_binary(argv);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (const std::string unknown = cli::unknown_command_message(app); !unknown.empty()) {
      fmt::print(stderr, "explica: {}\n", unknown);
      return cli::kExitBadInput;
    }
    app.exit(e);
    return cli::kExitBadInput;
  } catch (const cli::InputError& e) {
    fmt::print(stderr, "explica: {}\n", e.what());
    return cli::kExitBadInput;
  } catch (const formats::RecordFileError& e) {
    fmt::print(stderr, "explica: {}\n", e.what());
    return cli::kExitBadInput;
  } catch (const formats::DecodeError& e) {
    fmt::print(stderr, "explica: {}\n", e.what());
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "explica: {}\n", e.what());
    return cli::kExitBadInput;
  }
  return exit_code;
}
