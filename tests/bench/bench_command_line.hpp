// The benchmarks' command lines (CLI11, as the explica binary): --help prints the usage and exits
// 0, an unknown flag, a missing value or a bad value prints CLI11's message and exits 2.
//
//   CLI::App app{"what the benchmark does", "name_bench"};
//   app.add_option("--records", records, "records to send")->capture_default_str();
//   if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <type_traits>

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

}  // namespace explica::bench
