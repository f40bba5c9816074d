// What a user gets for a bad parameter, flag, pipeline file or output path: exit 2 at once, one
// message naming the parameter, the value and what is allowed, nothing created, nothing run.
// (Before: a negative count wrapped to 2^64-5 and filled the disk, c2=nan trained a nan model,
// a negative thread count aborted, `..` in a step id wrote outside the output folder.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/catalog/parameter_spec.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

class ParameterChecks : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch_{"explica-checks"};
  const fs::path dir_ = scratch_.path();

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  // A one-step pipeline whose output folder is inside dir_.
  fs::path generate_pipeline(const std::string& parameters, const std::string& extra = "") const {
    return write("p.toml", "name = \"p\"\noutput_dir = \"" + (dir_ / "out").string() + "\"\n" + extra +
                               "[[steps]]\nid = \"problems\"\nstage = \"generate\"\nparameters = { " + parameters +
                               " }\n");
  }

  // Runs explica; expects exit 2 within a few seconds with `message` in the output.
  void expect_refused(const std::string& arguments, const std::string& message) const {
    const auto start = std::chrono::steady_clock::now();
    const auto r = test::run_explica(arguments);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << arguments << "\n" << r.output;
    EXPECT_EQ(r.output.find("terminate called"), std::string::npos) << r.output;
    EXPECT_LT(seconds, 10) << arguments << " did work before refusing";
  }

};

constexpr const char* kCountMessage = "parameter 'count' = -5: must be an integer in [0, 10000000]";

TEST_F(ParameterChecks, NegativeCountIsRefusedOnTheCommandLine) {
  expect_refused("generate --count -5 -o " + (dir_ / "x.rec").string(),
                 "option --count = -5: must be an integer in [0, 10000000]");
  for (const char* bad : {"1.5", "abc", "1e400", "18446744073709551611"})
    expect_refused(std::string("generate --count ") + bad + " -o " + (dir_ / "x.rec").string(),
                   "must be an integer in [0, 10000000]");
  EXPECT_FALSE(fs::exists(dir_ / "x.rec"));
}

// The values of a dds:// endpoint's query are numbers like any flag's (issue 24 item 3): nan,
// inf, a real where an integer is meant, a wrapped negative are refused before any DDS work.
TEST_F(ParameterChecks, DdsEndpointOptionsAreExactNumbers) {
  for (const char* query : {"timeout=nan", "timeout=inf", "timeout=-1", "timeout=1e400", "timeout=", "domain=-1",
                            "domain=231", "domain=1.5", "readers=0", "readers=abc"}) {
    const std::string option = std::string(query).substr(0, std::string(query).find('='));
    expect_refused("stage generate -p count=1 -o 'dds://checked?" + std::string(query) + "'",
                   "option '" + option + "' = ");
  }
}

TEST_F(ParameterChecks, NegativeCountIsRefusedInAStageRun) {
  expect_refused("stage generate -p count=-5 -o " + (dir_ / "x.rec").string(), std::string("stage generate, ") + kCountMessage);
  EXPECT_FALSE(fs::exists(dir_ / "x.rec"));
}

TEST_F(ParameterChecks, NegativeCountInAPipelineFileIsRefusedByRunDryRunAndStatus) {
  const auto toml = generate_pipeline("domain = \"rover\", count = -5").string();
  // The message names the file, line and column of the step, then the parameter.
  for (const std::string& command : {"run " + toml, "run --dry-run " + toml, "status " + toml}) {
    expect_refused(command, toml + ":3:1: step problems: stage generate, " + std::string(kCountMessage));
  }
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "refused before the output folder was made";
}

TEST_F(ParameterChecks, BadOverridesAreRefusedByRunDryRunAndStatusAlike) {
  const auto toml = generate_pipeline("domain = \"rover\", count = 2").string();
  for (const std::string verb : {"run ", "run --dry-run ", "status "}) {
    expect_refused(verb + toml + " --set problems.count=-5", std::string("--set problems.count=-5: stage generate, ") + kCountMessage);
    expect_refused(verb + toml + " --set problems.foo=1", "parameter 'foo' = 1: not a parameter of generate");
    expect_refused(verb + toml + " --set problems.seed=abc", "parameter 'seed' = abc: must be an integer in [0, 18446744073709551615]");
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(ParameterChecks, RangesBetweenParametersAreCheckedByDryRunToo) {
  const auto toml = generate_pipeline("domain = \"rover\", count = 2");
  expect_refused("run --dry-run " + toml.string() + " --set problems.min_hidden=5 --set problems.max_hidden=2",
                 "step problems: stage generate: rover generator: hidden-goal range 5..2 is empty");
  // One override may need the next: each is checked alone, the combination after all of them.
  const auto r = test::run_explica("run --dry-run " + toml.string() +
                                   " --set problems.min_hidden=4 --set problems.max_hidden=5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(ParameterChecks, TrainerValuesAreCheckedBeforeTraining) {
  // No data needed: the check comes first.
  const std::string out = (dir_ / "m.rec").string();
  expect_refused("stage train --in sequences=" + (dir_ / "none.rec").string() + " -o " + out + " -p c2=nan",
                 "stage train, parameter 'c2' = nan: must be a finite number in [0, ");
  expect_refused("stage train --in sequences=" + (dir_ / "none.rec").string() + " -o " + out + " -p c2=abc",
                 "stage train, parameter 'c2' = abc: must be a finite number");
  expect_refused("train -p c2=nan -o " + out + " " + (dir_ / "none.txt").string(),
                 "option -p, parameter 'c2' = nan: must be a finite number");
  const auto toml = write("t.toml", "output_dir = \"" + (dir_ / "out").string() +
                                        "\"\n[[steps]]\nid = \"model\"\nstage = \"train\"\ninputs = { sequences = "
                                        "\"file:none.rec\" }\nparameters = { c2 = nan }\n");
  expect_refused("run --dry-run " + toml.string(), "parameter 'c2' = nan: must be a finite number");
  const auto good = write("good.toml", "output_dir = \"" + (dir_ / "out").string() +
                                           "\"\n[[steps]]\nid = \"model\"\nstage = \"train\"\ninputs = { sequences = "
                                           "\"file:none.rec\" }\nparameters = { c2 = 1.0 }\n");
  expect_refused("status " + good.string() + " --set model.c2=abc", "parameter 'c2' = abc: must be a finite number");
  expect_refused("run --dry-run " + good.string() + " --set model.threads=-1",
                 "parameter 'threads' = -1: must be an integer in [1, 256]");
}

TEST_F(ParameterChecks, NegativeThreadsAreRefusedNotAborted) {
  expect_refused("stage solve --in problems=" + (dir_ / "none.rec").string() + " -o " + (dir_ / "x.rec").string() +
                     " -p threads=-1",
                 "stage solve, parameter 'threads' = -1: must be an integer in [0, 256]");
  expect_refused("train --threads -1 -o " + (dir_ / "m.rec").string() + " " + (dir_ / "none.txt").string(),
                 "option --threads = -1: must be an integer in [1, 256]");
  expect_refused("plan --max-expansions -3 a.pddl b.pddl", "option --max-expansions = -3: must be an integer");
  expect_refused("plan --time-limit inf a.pddl b.pddl", "option --time-limit = inf: must be a finite number");
}

TEST_F(ParameterChecks, EnumerationsAreChecked) {
  expect_refused("stage solve --in problems=x.rec -o " + (dir_ / "x.rec").string() + " -p search=dfs",
                 "parameter 'search' = dfs: must be one of ff, gbfs, astar");
  expect_refused("stage featurize --in plans=x.rec -o " + (dir_ / "x.rec").string() + " -p templates=action,bogus",
                 "parameter 'templates' = action,bogus: must be one of paper, ours, or a comma-separated list of");
  expect_refused("stage permute --in plans=x.rec -o " + (dir_ / "x.rec").string() + " -p keep_original=yes",
                 "parameter 'keep_original' = yes: must be true or false");
}

TEST_F(ParameterChecks, StepIdsAndOutputsCannotLeaveTheOutputFolder) {
  for (const std::string id : {"../escape", "a/b", ".hidden", ""}) {
    const auto toml = write("p.toml", "output_dir = \"" + (dir_ / "out").string() + "\"\n[[steps]]\nid = \"" + id +
                                          "\"\nstage = \"generate\"\nparameters = { count = 1 }\n");
    const auto r = test::run_explica("run --dry-run " + toml.string());
    EXPECT_EQ(r.exit_code, 2) << id << "\n" << r.output;
    EXPECT_NE(r.output.find(id.empty() ? "a step needs id and stage" : "names must be 1-128 characters of [A-Za-z0-9_.-]"),
              std::string::npos)
        << r.output;
  }
  const auto toml = write("q.toml", "output_dir = \"" + (dir_ / "out").string() +
                                        "\"\n[[steps]]\nid = \"p_{x}\"\nforeach = { x = [\"ok\", \"../../up\"] }\n"
                                        "stage = \"generate\"\noutput = \"{x}.rec\"\nparameters = { count = 1 }\n");
  expect_refused("run " + toml.string(), "names must be");
  for (const std::string reserved : {"manifest.json", "report.md", "x.rec.tmp-12"}) {
    const auto own = write("own.toml", "output_dir = \"" + (dir_ / "out").string() +
                                           "\"\n[[steps]]\nid = \"a\"\nstage = \"generate\"\noutput = \"" + reserved +
                                           "\"\n");
    expect_refused("run --dry-run " + own.string(), "is a name the runner keeps for itself");
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_.parent_path() / "up.rec"));
}

TEST_F(ParameterChecks, PipelineFilesAreBounded) {
  // foreach beyond the step limit, unknown keys, TOML syntax errors: file:line:col, exit 2.
  std::string values;
  for (int k = 0; k < 200; ++k) values += (k ? ", " : "") + std::to_string(k);
  const auto big = write("big.toml", "[[steps]]\nid = \"s_{a}_{b}\"\nstage = \"generate\"\nforeach = { a = [" + values +
                                         "], b = [" + values + "] }\n");
  expect_refused("run --dry-run " + big.string(), "foreach makes more than 10000 steps");
  const auto unknown = write("unknown.toml", "name = \"u\"\nsteps_typo = 1\n[[steps]]\nid = \"a\"\nstage = \"generate\"\n");
  expect_refused("status " + unknown.string(), unknown.string() + ":2:1: unknown key 'steps_typo' in the pipeline");
  const auto step_key = write("stepkey.toml", "[[steps]]\nid = \"a\"\nstage = \"generate\"\nparamters = { count = 1 }\n");
  expect_refused("status " + step_key.string(), step_key.string() + ":4:1: unknown key 'paramters' in [[steps]]");
  const auto syntax = write("syntax.toml", "name = \"s\"\n[[steps]\n");
  expect_refused("run " + syntax.string(), syntax.string() + ":2:");
  const auto cycle = write("cycle.toml", "include = \"cycle.toml\"\n");
  expect_refused("status " + cycle.string(), "includes nest deeper than 8");
}

TEST_F(ParameterChecks, OutputToAMissingFolderIsAnErrorAndCreatesNothing) {
  const fs::path missing = dir_ / "nonexistent" / "dir";
  const std::string message = "folder " + missing.string() + " does not exist";
  expect_refused("stage generate -p count=1 -o " + (missing / "x.rec").string(), message);
  expect_refused("generate --count 1 -o " + (missing / "x.rec").string(), message);
  expect_refused("plan a.pddl b.pddl -o " + (missing / "x.plan").string(), message);
  expect_refused("train -o " + (missing / "m.rec").string() + " data.txt", message);
  EXPECT_FALSE(fs::exists(dir_ / "nonexistent"));
  // The runner does create its own output folder.
  const auto toml = generate_pipeline("domain = \"rover\", count = 1, seed = 3");
  const auto r = test::run_explica("run " + toml.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "problems.rec"));
}

TEST_F(ParameterChecks, TheRunnerRemovesStaleTemporariesOnly) {
  fs::create_directories(dir_ / "out");
  // pid 999999999 is above any pid_max: that writer is gone.
  std::ofstream(dir_ / "out" / "problems.rec.tmp-999999999-0") << "half a file";
  std::ofstream(dir_ / "out" / "manifest.json.tmp-999999999") << "{";
  std::ofstream(dir_ / "out" / "notes.tmp-keep") << "mine";
  std::ofstream(dir_ / "out" / "data.tmp") << "mine";
  const auto toml = generate_pipeline("domain = \"rover\", count = 1, seed = 3");
  // A dry run touches nothing.
  ASSERT_EQ(test::run_explica("run --dry-run " + toml.string()).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "problems.rec.tmp-999999999-0"));
  const auto r = test::run_explica("run " + toml.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("left by an interrupted write"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "problems.rec.tmp-999999999-0"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "manifest.json.tmp-999999999"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "notes.tmp-keep"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "data.tmp"));
}

TEST_F(ParameterChecks, UnknownCommandsNameTheWordAndListTheCommands) {
  auto r = test::run_explica("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown command 'frobnicate'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("generate"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run"), std::string::npos) << r.output;
  r = test::run_explica("labels frob");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown command 'labels frob' (labels commands: export, import"), std::string::npos)
      << r.output;
}

TEST(ParameterSpecs, AnIntegerIsAnInteger) {
  const auto count = pipelines::integer_parameter("count", 0, 10, "1", "");
  for (const char* good : {"0", "10", "7"}) EXPECT_FALSE(count.problem(pipelines::parameter_value_from_text(good))) << good;
  for (const char* bad : {"-5", "11", "1.5", "abc", "1e400", "", "true", "5.0", "[1]"})
    EXPECT_TRUE(count.problem(pipelines::parameter_value_from_text(bad))) << bad;
  const auto real = pipelines::real_parameter("c2", 0, 1, "1", "");
  for (const char* bad : {"nan", "inf", "-inf", "-0.5", "2", "1e400", "abc"})
    EXPECT_TRUE(real.problem(pipelines::parameter_value_from_text(bad))) << bad;
  EXPECT_FALSE(real.problem(pipelines::parameter_value_from_text("0.25")));
}

TEST(OutputPaths, InterruptedWriteNamesAreRecognisedExactly) {
  for (const char* yes : {"a.rec.tmp-12", "a.rec.tmp-12-0", "manifest.json.tmp-9"})
    EXPECT_TRUE(pipelines::is_interrupted_write_name(yes)) << yes;
  for (const char* no : {"a.rec", ".tmp-12", "a.tmp-", "a.tmp-x", "a.tmp-12-", "a.tmp-12-3-4", "a.tmp", "a.rec.tmp-1a"})
    EXPECT_FALSE(pipelines::is_interrupted_write_name(no)) << no;
}

}  // namespace
}  // namespace explica
