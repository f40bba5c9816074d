// The benchmarks' command lines (CLI11, as the explica binary): --help prints the usage and exits
// 0, an unknown flag, a missing value or a bad value prints CLI11's message and exits 2.
//
//   CLI::App app{"what the benchmark does", "name_bench"};
//   app.add_option("--records", records, "records to send")->capture_default_str();
//   if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace explica::bench {

inline constexpr int kExitBadUsage = 2;

// A check that an integer option is at least `minimum`, shown as POSITIVE, NONNEGATIVE or ">= N" in
// --help.  Unlike CLI::PositiveNumber it names the bound plainly, and it refuses "-5" for an unsigned
// option (CLI11 2.1 converts that with strtoull, wrapping it around to a huge count).
template <class T>
CLI::Validator at_least(T minimum) {
  static_assert(std::is_integral_v<T>);
  const std::string bound = std::to_string(minimum);
  const std::string name = minimum == 1 ? "POSITIVE" : minimum == 0 ? "NONNEGATIVE" : ">= " + bound;
  return CLI::Validator(
      [minimum, bound](std::string& input) -> std::string {
        T value{};
        const bool negative_text = input.find('-') != std::string::npos;
        if ((std::is_unsigned_v<T> && negative_text) || !CLI::detail::lexical_cast(input, value) || value < minimum)
          return "Value " + input + " is not an integer >= " + bound;
        return {};
      },
      name);
}

// Parses; returns the exit code when the program should stop now (after --help or a bad command line).
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadUsage;
  }
  return std::nullopt;
}

// The folder a benchmark reads its data from: `--data DIR`, by default a folder of the repository
// (EXPLICA_SOURCE_DIR/datasets/...).  Benchmarks call missing_data() before any work.
inline CLI::Option* add_data_option(CLI::App& app, std::string& dir, const std::string& what) {
  return app.add_option("--data", dir, what)->capture_default_str();
}

// Exit code 2 with one line saying where to put the data when any of `files` (relative to `dir`)
// is not a readable file; nullopt when all are there.  A benchmark never runs on nothing.
inline std::optional<int> missing_data(const char* benchmark, const std::string& dir, const std::vector<std::string>& files,
                                       const std::string& where_to_get_it) {
  for (const auto& file : files) {
    const auto path = std::filesystem::path(dir) / file;
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) {
      std::fprintf(stderr, "%s: %s is missing: %s, or give --data DIR\n", benchmark, path.string().c_str(),
                   where_to_get_it.c_str());
      return kExitBadUsage;
    }
  }
  return std::nullopt;
}

}  // namespace explica::bench
