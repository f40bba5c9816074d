// explica: one binary, one subcommand per job.  See command_registry.hpp for the exit codes.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <exception>

#include "formats/binary_codec.hpp"
#include "formats/record_file_format.hpp"
#include "pipelines/commands/command_registry.hpp"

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
