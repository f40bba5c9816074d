// Importing a user's own domain (issue 22 items 1, 2 and their tests of item 8), through the
// `explica` binary as a user runs it: problems and plans of IPC domains the code has no rules
// for (gripper, elevators, rovers) imported end to end; each import error exits 2 with
// file:line and writes nothing; and a pipeline with import_problems / import_plans steps reruns
// exactly the steps that depend on an edited, added or removed file (`explica status` lists them,
// `explica run` runs them and no other).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;
using explica::test::count;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::run_explica;

const fs::path kIpc = fs::path(EXPLICA_SOURCE_DIR) / "datasets" / "ipc";

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

template <class R>
std::vector<R> read_records(const fs::path& file) {
  std::vector<R> out;
  formats::RecordFileSource<R> source(file);
  for (R r; source.next(r);) out.push_back(r);
  return out;
}

class Import : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch_{"explica-import"};
  fs::path dir_ = scratch_.path();
};

TEST_F(Import, ProblemsAndPlansOfIpcDomainsEndToEnd) {
  struct Case {
    std::string folder, first, second;
    std::size_t problems;
  };
  for (const Case& c : {Case{"gripper", "prob01", "prob02", 10}, Case{"elevators-opt08-strips", "p01", "p02", 5},
                        Case{"rovers", "p01", "p02", 10}}) {
    SCOPED_TRACE(c.folder);
    const fs::path domain = kIpc / c.folder / "domain.pddl";
    const fs::path problems = dir_ / (c.folder + "-problems.rec");
    auto r = run_explica("import problems " + domain.string() + " --dir " + (kIpc / c.folder).string() + " -o " + problems.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr(std::to_string(c.problems) + " problems of domain"));
    const auto records = read_records<formats::Problem>(problems);
    ASSERT_EQ(records.size(), c.problems);
    EXPECT_EQ(records[0].problem_id, c.first) << "name order, the domain left out";
    EXPECT_EQ(records[1].problem_id, c.second);
    EXPECT_EQ(records[0].problem_pddl, slurp(kIpc / c.folder / (c.first + ".pddl")));
    EXPECT_FALSE(records[0].public_goal.empty());

    // Plans from another planner (here explica's own, written as IPC files), one numbered.
    const fs::path plans_dir = dir_ / (c.folder + "-plans");
    fs::create_directories(plans_dir);
    for (const auto& [problem, plan_file] : {std::pair{c.first, c.first + ".plan"}, std::pair{c.second, c.second + ".1.plan"},
                                             std::pair{c.second, c.second + ".2.soln"}}) {
      r = run_explica("plan " + domain.string() + " " + (kIpc / c.folder / (problem + ".pddl")).string() + " --search " +
                      (plan_file.find(".2.") != std::string::npos ? "gbfs" : "ff") + " -o " + (plans_dir / plan_file).string());
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    const fs::path plans = dir_ / (c.folder + "-plans.rec");
    r = run_explica("import plans " + problems.string() + " --dir " + plans_dir.string() + " -o " + plans.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("3 valid plans of " + std::to_string(c.problems) + " problems"));
    const auto imported = read_records<formats::Plan>(plans);
    ASSERT_EQ(imported.size(), 3u);
    EXPECT_EQ(imported[0].plan_id, c.first + "/import");
    EXPECT_EQ(imported[1].plan_id, c.second + "/import.1");
    EXPECT_EQ(imported[2].plan_id, c.second + "/import.2");
    EXPECT_EQ(imported[0].planner, "import:" + c.first + ".plan");
    EXPECT_EQ(imported[0].status, "solved");
    EXPECT_EQ(imported[0].problem.problem_id, c.first);
    EXPECT_FALSE(imported[0].actions.empty());
    // Same files, same bytes.
    const fs::path again = dir_ / (c.folder + "-plans-again.rec");
    ASSERT_EQ(run_explica("import plans " + problems.string() + " --dir " + plans_dir.string() + " -o " + again.string()).exit_code, 0);
    EXPECT_EQ(slurp(plans), slurp(again));
  }
}

TEST_F(Import, EachErrorExitsTwoWithFileAndLineAndWritesNothing) {
  const fs::path gripper = kIpc / "gripper" / "domain.pddl";
  const fs::path out = dir_ / "out.rec";
  auto expect_error = [&](const std::string& arguments, const std::string& message) {
    const auto r = run_explica(arguments + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << arguments;
    EXPECT_FALSE(fs::exists(out)) << "a failed import writes nothing: " << arguments;
  };
  // A problem of another domain, after a good one.
  expect_error("import problems " + gripper.string() + " " + (kIpc / "gripper/prob01.pddl").string() + " " +
                   (kIpc / "blocks/probBLOCKS-4-0.pddl").string(),
               "probBLOCKS-4-0.pddl:2:10: problem 'blocks-4-0' is of domain 'blocks', not of 'gripper-strips'");
  // A duplicate id.
  fs::create_directories(dir_ / "copy");
  fs::copy_file(kIpc / "gripper/prob01.pddl", dir_ / "copy/prob01.pddl");
  expect_error("import problems " + gripper.string() + " " + (dir_ / "copy/prob01.pddl").string() + " --dir " + (kIpc / "gripper").string(),
               "gripper/prob01.pddl:1: problem_id 'prob01' is also that of " + (dir_ / "copy/prob01.pddl").string() + ":1");
  // A syntax error.
  write(dir_ / "broken.pddl", "(define (problem b) (:domain gripper-strips)\n  (:objects rooma)\n  (:init (room rooma)\n");
  expect_error("import problems " + gripper.string() + " " + (dir_ / "broken.pddl").string(), (dir_ / "broken.pddl").string() + ":");
  // An observer manifest naming an atom outside the goal.
  write(dir_ / "observer.json", "{\"problems\": [\n  {\"problem_id\": \"prob01\",\n   \"public_goal\": [\"(at ball1 rooma)\"]}\n]}\n");
  expect_error("import problems " + gripper.string() + " " + (kIpc / "gripper/prob01.pddl").string() + " --manifest " +
                   (dir_ / "observer.json").string(),
               "observer.json:3: public goal atom (at ball1 rooma) of 'prob01' is not a goal atom");

  // Plans: an invalid plan names its file, the step's line and the precondition.
  const fs::path problems = dir_ / "problems.rec";
  ASSERT_EQ(run_explica("import problems " + gripper.string() + " --dir " + (kIpc / "gripper").string() + " -o " + problems.string()).exit_code, 0);
  write(dir_ / "prob01.plan", "; by hand\n(pick ball1 rooma left)\n(move rooma roomb)\n(pick ball2 rooma right)\n");
  expect_error("import plans " + problems.string() + " " + (dir_ / "prob01.plan").string(),
               "prob01.plan:4: invalid plan for prob01: step 3 (pick ball2 rooma right): precondition (at-robby rooma) does not hold");
  write(dir_ / "prob99.plan", "(move rooma roomb)\n");
  expect_error("import plans " + problems.string() + " " + (dir_ / "prob99.plan").string(), "prob99.plan:1: matches no problem");
  write(dir_ / "prob02.plan", "(move rooma roomb\n");
  expect_error("import plans " + problems.string() + " " + (dir_ / "prob02.plan").string(), "prob02.plan:1:1: missing ')'");
  // Usage.
  expect_error("import problems " + gripper.string(), "give PROBLEM files or --dir DIR");
}

// A pipeline on the user's own files: two import_problems steps (train, test) with their
// downstream steps, and an import_plans step.  Each edit reruns exactly what depends on it.
TEST_F(Import, EditingOneFileRerunsExactlyItsDependents) {
  const fs::path project = dir_ / "project";
  fs::create_directories(project / "train");
  fs::create_directories(project / "test");
  fs::create_directories(project / "plans");
  fs::copy_file(kIpc / "gripper/domain.pddl", project / "domain.pddl");
  for (const char* p : {"prob01", "prob02", "prob03"}) fs::copy_file(kIpc / "gripper" / (std::string(p) + ".pddl"), project / "train" / (std::string(p) + ".pddl"));
  fs::copy_file(kIpc / "gripper/prob04.pddl", project / "test/prob04.pddl");
  ASSERT_EQ(run_explica("plan " + (project / "domain.pddl").string() + " " + (project / "test/prob04.pddl").string() + " -o " +
                        (project / "plans/prob04.plan").string()).exit_code, 0);
  write(project / "own.toml", R"(name = "own"
[[steps]]
id = "train_problems"
stage = "import_problems"
parameters = { domain_file = "domain.pddl", problems = "train/*.pddl" }
[[steps]]
id = "train_plans"
stage = "solve"
inputs = { problems = "train_problems" }
[[steps]]
id = "train_passed"
stage = "label"
inputs = { plans = "train_plans" }
parameters = { labeler = "none" }
[[steps]]
id = "train_permuted"
stage = "permute"
inputs = { plans = "train_passed" }
parameters = { per_plan = 2 }
[[steps]]
id = "test_problems"
stage = "import_problems"
parameters = { domain_file = "domain.pddl", problems = "test/*.pddl" }
[[steps]]
id = "test_plans"
stage = "solve"
inputs = { problems = "test_problems" }
[[steps]]
id = "test_imported"
stage = "import_plans"
inputs = { problems = "test_problems" }
parameters = { plans = "plans/*.plan" }
)");
  const std::string pipeline = (project / "own.toml").string() + " --out " + (dir_ / "out").string();
  auto r = run_explica("run " + pipeline);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 7u) << r.output;
  EXPECT_EQ(read_records<formats::Problem>(dir_ / "out/train_problems.rec").size(), 3u);
  EXPECT_EQ(read_records<formats::Plan>(dir_ / "out/test_imported.rec").size(), 1u);
  r = run_explica("status " + pipeline);
  EXPECT_EQ(r.exit_code, 0) << r.output;

  // Lines of `explica status`, by step: "fresh" or the reason it would rerun.
  auto status = [&] {
    std::map<std::string, std::string> by_step;
    const auto s = run_explica("status " + pipeline);
    std::istringstream in(s.output);
    for (std::string line; std::getline(in, line);) {
      std::istringstream words(line);
      std::string id, state;
      words >> id >> state;
      std::string rest;
      std::getline(words, rest);
      if (!id.empty()) by_step[id] = state == "fresh" ? "fresh" : state + rest;
    }
    return by_step;
  };
  auto stale = [](const std::map<std::string, std::string>& s) {
    std::vector<std::string> out;
    for (const auto& [id, what] : s)
      if (what != "fresh") out.push_back(id);
    return out;
  };
  using Steps = std::vector<std::string>;

  // One train problem edited: its import step and everything after it, nothing of the test side.
  std::string text = slurp(project / "train/prob02.pddl");
  text.replace(text.find("(at ball1 roomb)"), 16, "(at ball1 rooma)");
  write(project / "train/prob02.pddl", text);
  auto s = status();
  EXPECT_EQ(stale(s), (Steps{"train_passed", "train_permuted", "train_plans", "train_problems"}));
  EXPECT_THAT(s["train_problems"], HasSubstr("file train/prob02.pddl of problems changed"));
  EXPECT_THAT(s["train_plans"], HasSubstr("input train_problems reruns"));
  r = run_explica("run " + pipeline);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 4u) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[test_plans] up to date"));
  EXPECT_TRUE(stale(status()).empty());

  // A plan file edited: only the step that imports it.
  write(project / "plans/prob04.plan", slurp(project / "plans/prob04.plan") + "; checked by hand\n");
  s = status();
  EXPECT_EQ(stale(s), (Steps{"test_imported"}));
  EXPECT_THAT(s["test_imported"], HasSubstr("file plans/prob04.plan of plans changed"));
  ASSERT_EQ(run_explica("run " + pipeline).exit_code, 0);

  // A test problem added: the test side only; the domain edited: both sides.
  fs::copy_file(kIpc / "gripper/prob05.pddl", project / "test/prob05.pddl");
  s = status();
  EXPECT_EQ(stale(s), (Steps{"test_imported", "test_plans", "test_problems"}));
  EXPECT_THAT(s["test_problems"], HasSubstr("file test/prob05.pddl of problems added"));
  r = run_explica("run " + pipeline);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "running stage"), 3u) << r.output;
  EXPECT_EQ(read_records<formats::Problem>(dir_ / "out/test_problems.rec").size(), 2u);
  fs::remove(project / "test/prob05.pddl");
  s = status();
  EXPECT_THAT(s["test_problems"], HasSubstr("file test/prob05.pddl of problems removed"));
  EXPECT_EQ(stale(s).size(), 3u);
  write(project / "domain.pddl", slurp(project / "domain.pddl") + "\n; edited\n");
  EXPECT_EQ(stale(status()).size(), 7u);

  // A glob that matches nothing is an error before any step runs.
  r = run_explica("status " + pipeline + " --set test_problems.problems=nothing/*.pddl");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("problems 'nothing/*.pddl' matches no file"));
}

}  // namespace
}  // namespace explica
