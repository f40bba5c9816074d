// Issue 33 as a user meets it: every reader of a file the user names refuses a FIFO (and
// anything else that is not a regular file) at once, exit 2, "FILE: is a FIFO (named pipe), ..."
// — the round's findings were `import problems D fifo.pddl`, `import plans P fifo.plan` and
// `-p tasks_file=FIFO` waiting forever; folder walks and globs say what they leave out and why,
// and fail on a .pddl/.plan entry they cannot read unless --skip-unreadable; every environment
// variable explica reads is checked with the flag rules (SLURM_ARRAY_TASK_ID=abc is exit 2, not
// shard 0); every JSON parse error names its file with line and column.  Each command runs under
// `timeout 20`: a hang is exit 124, a failure, not a stuck suite.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "pipelines/catalog/environment.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica::pipelines {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const fs::path kSource = EXPLICA_SOURCE_DIR;
const std::string kGripper = (kSource / "datasets/ipc/gripper").string();

class SpecialFiles : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch{"explica-special-files"};
  std::string at(const std::string& name) const { return (scratch.path() / name).string(); }
  std::string fifo(const std::string& name) const {
    EXPECT_EQ(::mkfifo(at(name).c_str(), 0644), 0) << std::strerror(errno);
    return at(name);
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(at(name), std::ios::binary) << text;
    return at(name);
  }
  // `explica ARGS` with ENV before it, at most 20 s.
  static test::CommandResult explica(const std::string& args, const std::string& env = "") {
    return test::run_shell(env + (env.empty() ? "" : " ") + "timeout 20 " + EXPLICA_BINARY + " " + args + " 2>&1");
  }
  // Problems of gripper prob01 and prob02 as records, and a plan for prob01.
  std::string problems() const {
    const std::string out = at("problems.rec");
    const auto r = explica("import problems " + kGripper + "/domain.pddl " + kGripper + "/prob01.pddl " + kGripper +
                           "/prob02.pddl -o " + out);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }
  static void expect_refused(const test::CommandResult& r, const std::string& message) {
    EXPECT_EQ(r.exit_code, 2) << r.output;  // 124: it hung until timeout killed it
    EXPECT_THAT(r.output, HasSubstr(message));
  }
};

TEST_F(SpecialFiles, EveryReaderRefusesAFifoAtOnce) {
  const std::string f = fifo("input");
  const std::string is_fifo = f + ": is a FIFO (named pipe), not a regular file";
  const std::string domain = kGripper + "/domain.pddl", problem = kGripper + "/prob01.pddl";
  const std::string recs = problems();
  // The round's three findings.
  expect_refused(explica("import problems " + domain + " " + f + " -o " + at("p.rec")), is_fifo);
  expect_refused(explica("import plans " + recs + " " + f + " -o " + at("plans.rec")), is_fifo);
  ASSERT_EQ(explica("stage solve --in problems=" + recs + " -o " + at("solved.rec") + " -p threads=1").exit_code, 0);
  expect_refused(explica("stage label --in plans=" + at("solved.rec") + " -o " + at("l.rec") + " -p labeler=causal -p tasks_file=" + f),
                 is_fifo);
  // And every other reader of a named file.
  expect_refused(explica("import problems " + f + " " + problem + " -o " + at("p.rec")), is_fifo);
  expect_refused(explica("import problems " + domain + " " + problem + " --manifest " + f + " -o " + at("p.rec")), is_fifo);
  expect_refused(explica("plan " + domain + " " + f), is_fifo);
  expect_refused(explica("validate " + domain + " " + problem + " " + f), is_fifo);
  expect_refused(explica("records cat " + f), is_fifo);
  expect_refused(explica("labels import " + at("solved.rec") + " " + f + " -o " + at("x.rec")), is_fifo);
  expect_refused(explica("labels import " + at("solved.rec") + " " + write("l.jsonl", "") + " --tasks " + f + " -o " + at("x.rec")), is_fifo);
  expect_refused(explica("train " + f + " -o " + at("m.rec")), is_fifo);
  expect_refused(explica("run " + f), is_fifo);
  expect_refused(explica("slurm-task " + f + " --shard 0"), is_fifo);
  expect_refused(explica("serve --plans " + f + " --labels " + at("labels.jsonl") + " --port 0"), is_fifo);
  expect_refused(explica("serve --plans " + at("solved.rec") + " --labels " + f + " --port 0"), is_fifo);
  // A pipeline's *_file parameter: the runner hashes it for the run id, through the same reader.
  const std::string toml = write("p.toml", "name = \"p\"\noutput_dir = \"" + at("out") + "\"\n[[steps]]\nid = \"labeled\"\nstage = \"label\"\ninputs = { plans = \"file:solved.rec\" }\n"
                                           "parameters = { labeler = \"causal\", tasks_file = \"input\" }\n");
  expect_refused(explica("run " + toml), is_fifo);
  EXPECT_FALSE(fs::exists(at("x.rec")));
  EXPECT_FALSE(fs::exists(at("labels.jsonl")));
}

TEST_F(SpecialFiles, FolderWalksSayWhatTheySkipAndFailOnAnUnreadableEntry) {
  const fs::path dir = scratch.path() / "problems";
  fs::create_directory(dir);
  fs::copy_file(kGripper + "/prob01.pddl", dir / "prob01.pddl");
  fs::copy_file(kGripper + "/prob02.pddl", dir / "prob02.pddl");
  fs::create_symlink("loop-b.pddl", dir / "loop-a.pddl");
  fs::create_symlink("loop-a.pddl", dir / "loop-b.pddl");
  fs::create_symlink("self.pddl", dir / "self.pddl");
  ASSERT_EQ(::mkfifo((dir / "waiting.pddl").c_str(), 0644), 0);
  write("problems/notes.txt", "not a problem");
  fs::create_directory(dir / "old");
  const std::string command = "import problems " + kGripper + "/domain.pddl --dir " + dir.string() + " -o " + at("p.rec");
  const auto failed = explica(command);
  EXPECT_EQ(failed.exit_code, 2) << failed.output;
  const std::string where = "--dir " + dir.string() + ": ";
  EXPECT_THAT(failed.output, HasSubstr(where + "skipped " + (dir / "loop-a.pddl").string() + ": a symbolic link loop"));
  EXPECT_THAT(failed.output, HasSubstr(where + "skipped " + (dir / "loop-b.pddl").string() + ": a symbolic link loop"));
  EXPECT_THAT(failed.output, HasSubstr(where + "skipped " + (dir / "self.pddl").string() + ": a symbolic link to itself"));
  EXPECT_THAT(failed.output, HasSubstr(where + "skipped " + (dir / "waiting.pddl").string() +
                                       ": is a FIFO (named pipe), not a regular file (expected a PDDL problem file)"));
  EXPECT_THAT(failed.output, HasSubstr(where + "left out 2 entries not named *.pddl: notes.txt, old/"));
  EXPECT_THAT(failed.output, HasSubstr("explica: " + (dir / "loop-a.pddl").string() + ": a symbolic link loop"));
  EXPECT_THAT(failed.output, HasSubstr("(--skip-unreadable leaves such entries out)"));
  EXPECT_FALSE(fs::exists(at("p.rec")));

  const auto skipped = explica(command + " --skip-unreadable");
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_THAT(skipped.output, HasSubstr(where + "skipped " + (dir / "self.pddl").string() + ": a symbolic link to itself"));
  EXPECT_THAT(skipped.output, HasSubstr(at("p.rec") + ": 2 problems of domain gripper-strips"));

  // import plans --dir: the same rules for *.plan / *.soln.
  const fs::path plans = scratch.path() / "plans";
  fs::create_directory(plans);
  ASSERT_EQ(::mkfifo((plans / "prob01.plan").c_str(), 0644), 0);
  const auto plan_walk = explica("import plans " + at("p.rec") + " --dir " + plans.string() + " -o " + at("plans.rec"));
  EXPECT_EQ(plan_walk.exit_code, 2) << plan_walk.output;
  EXPECT_THAT(plan_walk.output, HasSubstr("--dir " + plans.string() + ": skipped " + (plans / "prob01.plan").string() +
                                          ": is a FIFO (named pipe), not a regular file (expected a plan file)"));
}

TEST_F(SpecialFiles, APipelineGlobNamesWhatItSkipsAndFailsUnlessToldToSkip) {
  const fs::path dir = scratch.path() / "own";
  fs::create_directory(dir);
  fs::copy_file(kGripper + "/domain.pddl", dir / "domain.pddl");
  fs::copy_file(kGripper + "/prob01.pddl", dir / "prob01.pddl");
  ASSERT_EQ(::mkfifo((dir / "prob02.pddl").c_str(), 0644), 0);
  const std::string steps = "[[steps]]\nid = \"problems\"\nstage = \"import_problems\"\n"
                            "parameters = { domain_file = \"own/domain.pddl\", problems = \"own/*.pddl\"";
  const auto failed = explica("run " + write("glob.toml", "name = \"glob\"\noutput_dir = \"" + at("out") + "\"\n" + steps + " }\n"));
  EXPECT_EQ(failed.exit_code, 2) << failed.output;
  EXPECT_THAT(failed.output, HasSubstr("skipped " + (dir / "prob02.pddl").string() + ": is a FIFO (named pipe)"));
  const auto skipped = explica("run " + write("skip.toml", "name = \"skip\"\noutput_dir = \"" + at("out") + "\"\n" + steps + ", skip_unreadable = true }\n"));
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_THAT(skipped.output, HasSubstr("skipped " + (dir / "prob02.pddl").string() + ": is a FIFO (named pipe)"));
}

TEST_F(SpecialFiles, EnvironmentValuesAreCheckedLikeFlags) {
  const std::string spec = write("spec.json", "{}");
  const auto abc = explica("slurm-task " + spec, "SLURM_ARRAY_TASK_ID=abc");
  expect_refused(abc, "environment variable SLURM_ARRAY_TASK_ID = abc: must be an integer in [0, 1099511627776]");
  expect_refused(explica("slurm-task " + spec, "SLURM_ARRAY_TASK_ID=-1"), "SLURM_ARRAY_TASK_ID = -1: must be an integer");
  expect_refused(explica("slurm-task " + spec, "SLURM_ARRAY_TASK_ID=1.5"), "SLURM_ARRAY_TASK_ID = 1.5: must be an integer");
  // Any command checks the whole table before its work: a DDS domain that is no number, a
  // timeout that is not positive, a CPU count of zero.
  expect_refused(explica("records stat " + problems(), "EXPLICA_DDS_DOMAIN=abc"),
                 "environment variable EXPLICA_DDS_DOMAIN = abc: must be an integer in [0, 230]");
  expect_refused(explica("stages", "EXPLICA_DDS_TIMEOUT=-3"), "environment variable EXPLICA_DDS_TIMEOUT = -3: must be");
  expect_refused(explica("stages", "SLURM_CPUS_PER_TASK=0"), "environment variable SLURM_CPUS_PER_TASK = 0: must be");
  // Presence only: CYCLONEDDS_URI may hold an XML document.
  EXPECT_EQ(explica("stages", "CYCLONEDDS_URI='<CycloneDDS>\n</CycloneDDS>'").exit_code, 0);
  EXPECT_EQ(explica("stages", "SLURM_ARRAY_TASK_ID=").exit_code, 0);  // empty is unset
}

TEST_F(SpecialFiles, JsonParseErrorsNameTheFileLineAndColumn) {
  const std::string spec = write("spec.json", "{\"stage\": \"solve\",\n \"shards\": [");
  const auto truncated = explica("slurm-task " + spec + " --shard 0");
  expect_refused(truncated, spec + ": not JSON: line 2, column 13: syntax error");
  EXPECT_THAT(truncated.output, Not(HasSubstr("[json.exception")));
  const std::string typed = write("typed.json", "{\"stage\": 5}");
  const auto wrong = explica("slurm-task " + typed + " --shard 0");
  expect_refused(wrong, typed + ": not a Slurm task spec: ");
  EXPECT_THAT(wrong.output, Not(HasSubstr("[json.exception")));
  // A dataset manifest (`explica status` reads the pipeline's), cut short.
  const std::string toml = write("m.toml", "name = \"m\"\noutput_dir = \"" + at("out") + "\"\n[[steps]]\nid = \"g\"\nstage = \"generate\"\n"
                                           "parameters = { count = 1 }\n");
  fs::create_directories(scratch.path() / "out");
  const std::string manifest = write("out/manifest.json", "{\"pipeline\": \"m\", \"steps\": {");
  const auto status = explica("status " + toml);
  EXPECT_EQ(status.exit_code, 2) << status.output;
  EXPECT_THAT(status.output, HasSubstr(manifest + ": not JSON: line 1, column "));
  EXPECT_THAT(status.output, Not(HasSubstr("[json.exception")));
}

// Every getenv(...) in the tree names a variable of the one table (catalog/environment.hpp), so
// no reader can skip the check; and every variable of the table is read somewhere.
TEST(EnvironmentTable, EveryVariableReadIsDeclaredAndEveryDeclaredOneIsRead) {
  std::set<std::string> read;
  const std::regex getenv_call(R"re((?:getenv|environment_value<[a-z0-9_:]+>|environment_(?:text|integer))\(\s*"([A-Z0-9_]+)")re");
  for (const char* top : {"formats", "planner", "crf", "stages", "pipelines"})
    for (const auto& entry : fs::recursive_directory_iterator(kSource / top)) {
      const auto ext = entry.path().extension();
      if (ext != ".cpp" && ext != ".hpp") continue;
      const std::string text = test::slurp(entry.path());
      for (std::sregex_iterator it(text.begin(), text.end(), getenv_call), end; it != end; ++it) read.insert((*it)[1]);
    }
  std::set<std::string> declared;
  for (const auto& v : environment_variables()) declared.insert(v.spec.name);
  for (const auto& name : read) EXPECT_TRUE(declared.count(name)) << name << " is read but not declared in catalog/environment.cpp";
  for (const auto& name : declared) EXPECT_TRUE(read.count(name)) << name << " is declared but nothing reads it";
}

}  // namespace
}  // namespace explica::pipelines
