// The `explica` command is two executables (pipelines/CMakeLists.txt): the planning front runs
// plan, validate and explain itself and hands every other command to explica-full beside it.
// What a user relies on: every command answers through build/explica as before, with the same
// exit codes; planning loads none of the runner's libraries (the point of the front: a planner's
// process, issue 32); and a front without explica-full beside it says so instead of failing
// obscurely.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/pipelines/command_runner.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

const std::string kIpc = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/";

TEST(PlanningFront, EveryCommandAnswersThroughExplica) {
  const auto plan = test::run_explica("plan " + kIpc + "gripper/domain.pddl " + kIpc + "gripper/prob01.pddl -q");
  EXPECT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_NE(plan.output.find("plan length 11"), std::string::npos) << plan.output;
  const auto records = test::run_explica("records --help");  // explica-full's
  EXPECT_EQ(records.exit_code, 0) << records.output;
  EXPECT_NE(records.output.find("Usage: explica records"), std::string::npos) << records.output;
  const auto help = test::run_explica("--help");  // the whole list is explica-full's
  EXPECT_EQ(help.exit_code, 0);
  for (const char* command : {"plan", "validate", "explain", "run", "serve", "worker", "records"})
    EXPECT_NE(help.output.find(command), std::string::npos) << command;
  const auto unknown = test::run_explica("bogus");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("unknown command 'bogus'"), std::string::npos) << unknown.output;
  const auto bad_flag = test::run_explica("plan --no-such-flag a b");
  EXPECT_EQ(bad_flag.exit_code, 2) << bad_flag.output;
}

// Planning maps no shared library of the runner (DDS, OpenSSL, SuiteSparse, cpp-httplib,
// toml++): /proc/PID/maps of a running `explica plan` (an A* search of a few seconds, stopped
// by its expansion limit).
TEST(PlanningFront, PlanningLoadsNoRunnerLibrary) {
  const auto maps = test::run_shell(
      "sh -c '" + std::string(EXPLICA_BINARY) + " plan " + kIpc + "blocks/domain.pddl " + kIpc +
      "blocks/probBLOCKS-10-0.pddl -q --search astar --max-expansions 30000 >/dev/null 2>&1 & pid=$!; sleep 0.3; "
      "cat /proc/$pid/maps; wait $pid'");
  ASSERT_NE(maps.output.find("explica"), std::string::npos) << "the planner had already exited:\n" << maps.output;
  for (const char* library : {"libddsc", "libcrypto", "libssl", "libcholmod", "libcpp-httplib", "libtomlplusplus", "libblas"})
    EXPECT_EQ(maps.output.find(library), std::string::npos) << library << " is mapped:\n" << maps.output;
}

TEST(PlanningFront, WithoutExplicaFullItSaysSo) {
  const fs::path dir = fs::temp_directory_path() / ("explica-front-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(EXPLICA_BINARY, dir / "explica");
  const auto alone = test::run_shell((dir / "explica").string() + " records --help 2>&1");
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.output.find("explica-full"), std::string::npos) << alone.output;
  EXPECT_NE(alone.output.find("cannot be run"), std::string::npos) << alone.output;
  // ...while planning still works alone.
  const auto plan =
      test::run_shell((dir / "explica").string() + " plan " + kIpc + "gripper/domain.pddl " + kIpc + "gripper/prob01.pddl -q 2>&1");
  EXPECT_EQ(plan.exit_code, 0) << plan.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace explica
