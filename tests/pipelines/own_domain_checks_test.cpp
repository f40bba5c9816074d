// Issue 31 from the command line: a tasks file that cannot match the domain is FILE:LINE, exit 2
// (label stage and `explica serve --tasks`); a model of another domain is refused (exit 2, both
// names) by explain, plan --search ff-expd, score and the score stage, unless
// --allow-other-domain; a run saves its settings, `status` reads them back and `--set-file`
// repeats them; the manifest records every file a step read.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

const std::string kIpc = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/";

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(OwnDomainChecks, TasksFileLinesThatCannotMatchTheDomainAreFileLineErrors) {
  test::ScratchDirectory scratch("explica-own-checks");
  const std::string p = scratch.path().string() + "/";
  ASSERT_EQ(test::run_explica("import problems " + kIpc + "gripper/domain.pddl " + kIpc + "gripper/prob01.pddl -o " + p +
                              "problems.rec")
                .exit_code,
            0);
  ASSERT_EQ(test::run_explica("stage solve --in problems=" + p + "problems.rec -o " + p + "plans.rec").exit_code, 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"# gripper\ntask DELIVER-$1: delivered * *\n", "bad.tasks:2: "},  // unknown predicate
      {"task DELIVER-$1: at * * *\n", "bad.tasks:1: "},                  // wrong arity
      {"task DELIVER-$3: at * *\n", "bad.tasks:1: "},                    // $N past the arity
      {"task DELIVER-$0: at * *\n", "bad.tasks:1: "},                    // $0
      {"task : at * *\n", "bad.tasks:1: "},                              // empty name
  };
  for (const auto& [text, where] : cases) {
    write(p + "bad.tasks", text);
    const auto label = test::run_explica("stage label --in plans=" + p + "plans.rec -o " + p + "labeled.rec -p labeler=causal -p tasks_file=" +
                                         p + "bad.tasks");
    EXPECT_EQ(label.exit_code, 2) << text << label.output;
    EXPECT_NE(label.output.find(where), std::string::npos) << text << label.output;
    EXPECT_FALSE(fs::exists(p + "labeled.rec")) << text;
    const auto serve = test::run_explica("serve --plans " + p + "plans.rec --labels " + p + "l.jsonl --port 0 --tasks " + p + "bad.tasks");
    EXPECT_EQ(serve.exit_code, 2) << text << serve.output;
    EXPECT_NE(serve.output.find(where), std::string::npos) << text << serve.output;
  }
}

TEST(OwnDomainChecks, AModelOfAnotherDomainIsRefusedNamingBothUnlessAllowed) {
  test::ScratchDirectory scratch("explica-own-checks");
  const std::string p = scratch.path().string() + "/";
  const auto ok = [](const test::CommandResult& r) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.exit_code == 0;
  };
  ASSERT_TRUE(ok(test::run_explica("import problems " + kIpc + "gripper/domain.pddl " + kIpc + "gripper/prob01.pddl " + kIpc +
                                   "gripper/prob02.pddl -o " + p + "problems.rec")));
  ASSERT_TRUE(ok(test::run_explica("stage candidates --in problems=" + p + "problems.rec -o " + p + "plans.rec -p count=2")));
  ASSERT_TRUE(ok(test::run_explica("stage label --in plans=" + p + "plans.rec -o " + p + "labeled.rec -p labeler=causal -p tasks_file=" +
                                   kIpc + "gripper/domain.tasks")));
  ASSERT_TRUE(ok(test::run_explica("stage featurize --in plans=" + p + "labeled.rec -o " + p + "features.rec -p templates=action,state")));
  ASSERT_TRUE(ok(test::run_explica("stage train --in sequences=" + p + "features.rec -o " + p + "model.rec -p max_iterations=5")));
  // The rovers task and one of its plans.
  const std::string rd = kIpc + "rovers/domain.pddl", rp = kIpc + "rovers/p01.pddl";
  ASSERT_TRUE(ok(test::run_explica("plan " + rd + " " + rp + " -o " + p + "rovers.plan")));
  const auto expect_refused = [&](const std::string& arguments) {
    const auto r = test::run_explica(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
    EXPECT_NE(r.output.find("gripper-strips"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("'rover'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("allow"), std::string::npos) << r.output;
  };
  expect_refused("explain " + rd + " " + rp + " " + p + "rovers.plan --model " + p + "model.rec");
  expect_refused("plan " + rd + " " + rp + " --search ff-expd --model " + p + "model.rec");
  expect_refused("score " + rd + " " + rp + " " + p + "rovers.plan --model " + p + "model.rec");
  ASSERT_TRUE(ok(test::run_explica("import problems " + rd + " " + rp + " -o " + p + "rovers.rec")));
  expect_refused("stage synthesize --in problems=" + p + "rovers.rec --in model=" + p + "model.rec -o " + p + "expd.rec");
  EXPECT_TRUE(ok(test::run_explica("explain " + rd + " " + rp + " " + p + "rovers.plan --model " + p +
                                   "model.rec --allow-other-domain")));
  // Its own domain: accepted.
  ASSERT_TRUE(ok(test::run_explica("plan " + kIpc + "gripper/domain.pddl " + kIpc + "gripper/prob01.pddl -o " + p + "g.plan")));
  EXPECT_TRUE(ok(test::run_explica("explain " + kIpc + "gripper/domain.pddl " + kIpc + "gripper/prob01.pddl " + p +
                                   "g.plan --model " + p + "model.rec")));
}

TEST(OwnDomainChecks, ARunSavesItsSettingsStatusReadsThemAndSetFileRepeatsThem) {
  test::ScratchDirectory scratch("explica-own-checks");
  const fs::path d = scratch.path();
  fs::create_directories(d / "g");
  for (const char* f : {"domain.pddl", "prob01.pddl", "prob02.pddl"}) fs::copy_file(kIpc + "gripper/" + f, d / "g" / f);
  write(d / "own.toml",
        "name = \"own\"\n\n[[steps]]\nid = \"problems\"\nstage = \"import_problems\"\n"
        "parameters = { domain_file = \"g/domain.pddl\", problems = \"g/prob*.pddl\" }\n\n"
        "[[steps]]\nid = \"plans\"\nstage = \"solve\"\ninputs = { problems = \"problems\" }\n");
  const std::string pipeline = (d / "own.toml").string(), out = (d / "out").string();
  const auto run = test::run_explica("run " + pipeline + " --out " + out + " --set plans.max_evaluations=1000 --set plans.search=gbfs");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("[solve] 2 problems, 0 unsolved"), std::string::npos) << run.output;
  const std::string settings = test::slurp(d / "out" / "settings.txt");
  EXPECT_NE(settings.find("plans.max_evaluations=1000\nplans.search=gbfs\n"), std::string::npos) << settings;
  const std::string manifest = test::slurp(d / "out" / "manifest.json");
  EXPECT_NE(manifest.find("\"settings\""), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("g/prob02.pddl"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("domain_file"), std::string::npos) << manifest;
  // status without --set: the run's own settings, so fresh; with the defaults: stale.
  const auto status = test::run_explica("status " + pipeline + " --out " + out);
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("settings of the last run"), std::string::npos) << status.output;
  EXPECT_EQ(test::run_explica("status " + pipeline + " --out " + out + " --no-saved-settings").exit_code, 1);
  const auto again = test::run_explica("run " + pipeline + " --out " + out + " --set-file " + out + "/settings.txt");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find(": 0 of 2 steps ran"), std::string::npos) << again.output;
  write(d / "bad-settings.txt", "# comment\nplans.search\n");
  const auto bad = test::run_explica("run " + pipeline + " --out " + out + " --set-file " + (d / "bad-settings.txt").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad-settings.txt:2:"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace explica
