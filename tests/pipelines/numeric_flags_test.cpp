// Every numeric flag of every command goes through the one parameter checker (issue 24, item 3:
// `explica worker --lease nan` started a worker, because CLI::Range lets nan through).  The test
// installs the very commands of the binary (the explica_commands object library) into a
// CLI::App, walks every subcommand, and for every option whose type is a number requires the
// checker's validator (kFlagCheckName) — so a flag added tomorrow with CLI::Range, or with no
// check, fails here.  Then it runs the real binary with nan, inf, -1 and huge values for each
// of them and expects exit 2 with the checker's message, before any work starts.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "tests/pipelines/command_runner.hpp"

namespace explica::test {
namespace {

struct NumericFlag {
  std::vector<std::string> command;  // e.g. {"dds", "send"}
  std::string flag;                  // the longest name, e.g. "--batch-latency-ms"; positionals: NAME
  CLI::Option* option = nullptr;
  bool positional = false;
};

bool numeric_type(const CLI::Option* option) {
  std::string type = option->get_type_name();
  type = type.substr(0, type.find(':'));
  return type == "INT" || type == "UINT" || type == "FLOAT" || type == "NUMBER" || type.rfind("INT", 0) == 0;
}

void collect(CLI::App* app, std::vector<std::string> path, std::vector<NumericFlag>& out) {
  for (CLI::Option* option : app->get_options()) {
    if (!numeric_type(option)) continue;
    const bool positional = option->get_lnames().empty() && option->get_snames().empty();
    const std::string flag = positional ? option->get_name()
                             : option->get_lnames().empty() ? "-" + option->get_snames().front()
                                                              : "--" + option->get_lnames().front();
    out.push_back({path, flag, option, positional});
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) {
    auto deeper = path;
    deeper.push_back(sub->get_name());
    collect(sub, deeper, out);
  }
}

std::string joined(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + w;
  return s;
}

class NumericFlags : public ::testing::Test {
 protected:
  void SetUp() override {
    cli::install_all_commands(app_, exit_code_);
    collect(&app_, {}, flags_);
  }
  CLI::App app_{"explica"};
  int exit_code_ = 0;
  std::vector<NumericFlag> flags_;
};

TEST_F(NumericFlags, TheTableCoversTheFlagsTheIssueNamed) {
  // The walk must find flags at every depth, or the other tests would check nothing.
  std::vector<std::string> names;
  for (const auto& f : flags_) names.push_back(joined(f.command) + " " + f.flag);
  for (const std::string expected : {"worker --lease", "worker --threads", "worker --domain", "dds send --batch-bytes",
                                     "dds send --batch-latency-ms", "dds receive --timeout", "run --shard-size",
                                     "run --min-workers", "serve --port", "dds keys init --days", "gc --keep"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected << " not found in "
                                                                             << ::testing::PrintToString(names);
  EXPECT_GE(flags_.size(), 25u);
}

TEST_F(NumericFlags, EveryNumericFlagHasTheParameterChecker) {
  for (const auto& f : flags_) {
    bool checked = false;
    try {
      checked = f.option->get_validator(pipelines::kFlagCheckName) != nullptr;
    } catch (const CLI::OptionNotFound&) {
      checked = false;
    }
    EXPECT_TRUE(checked) << "explica " << joined(f.command) << " " << f.flag << " (" << f.option->get_type_name()
                         << ") is numeric but not checked by pipelines::flag_check (parameter_spec.hpp)";
  }
}

TEST_F(NumericFlags, NanInfNegativeAndHugeValuesAreRefusedWithTheCheckersMessage) {
  // -1 is a fine value for no numeric flag explica has today; a flag that allows negatives would
  // be listed here with its reason.
  const std::vector<std::string> values = {"nan", "inf", "-inf", "-1", "1e400", "1e300", "99999999999999999999"};
  for (const auto& f : flags_) {
    CLI::Validator* check = nullptr;
    try {
      check = f.option->get_validator(pipelines::kFlagCheckName);
    } catch (const CLI::OptionNotFound&) {
      continue;  // reported by EveryNumericFlagHasTheParameterChecker
    }
    for (std::string value : values) {
      const std::string shown = value;
      try {
        (*check)(value);
        ADD_FAILURE() << "explica " << joined(f.command) << " " << f.flag << " = " << shown << " was accepted";
      } catch (const cli::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(" = " + shown + ": must be"), std::string::npos) << e.what();
      }
    }
  }
}

TEST_F(NumericFlags, TheBinaryExitsTwoOnNanForEveryFlagBeforeAnyWork) {
  for (const auto& f : flags_) {
    if (f.positional) continue;  // none today; they would need their required neighbours
    // `timeout`: a flag that slipped through would start a worker or a server and never end.
    const auto result = run_shell("timeout -s KILL 20 " + std::string(EXPLICA_BINARY) + " " + joined(f.command) + " " +
                                  f.flag + "=nan 2>&1 </dev/null");
    EXPECT_EQ(result.exit_code, 2) << "explica " << joined(f.command) << " " << f.flag << "=nan:\n" << result.output;
    EXPECT_NE(result.output.find("option " + f.flag + " = nan: must be"), std::string::npos)
        << "explica " << joined(f.command) << " " << f.flag << "=nan:\n" << result.output;
  }
}

}  // namespace
}  // namespace explica::test
