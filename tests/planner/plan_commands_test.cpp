// End to end: `explica plan` and `explica validate` as a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "planner_test_support.hpp"
#include "tests/pipelines/command_runner.hpp"

namespace explica::planner {
namespace {

using ::testing::HasSubstr;

struct CommandRun {
  int code;
  std::string out;
};

CommandRun run(const std::string& args) {
  const test::CommandResult r = test::run_explica(args);
  return {r.exit_code, r.output};
}

// A scratch directory per test, removed afterwards.
class PlanCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("explica-plan-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string temp(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

TEST_F(PlanCommand, SolvesWritesAndValidates) {
  const std::string d = testing::ipc("rovers/domain.pddl"), p = testing::ipc("rovers/p01.pddl"), out = temp("p01.plan");
  for (std::string search : {"ff", "gbfs", "astar"}) {
    CommandRun r = run("plan " + d + " " + p + " --search " + search + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("expansions"));
    EXPECT_THAT(r.out, HasSubstr("plan cost"));
    CommandRun v = run("validate " + d + " " + p + " " + out);
    EXPECT_EQ(v.code, 0) << v.out;
    EXPECT_THAT(v.out, HasSubstr("valid"));
  }
  // Drop the first line: invalid, with the failing step and precondition named.
  std::ifstream in(out);
  std::string first, rest, line;
  std::getline(in, first);
  while (std::getline(in, line)) rest += line + "\n";
  std::ofstream(temp("bad.plan")) << rest;
  CommandRun v = run("validate " + d + " " + p + " " + temp("bad.plan"));
  EXPECT_EQ(v.code, 1) << v.out;
  EXPECT_THAT(v.out, HasSubstr("invalid: step"));
  EXPECT_THAT(v.out, HasSubstr("does not hold"));
}

TEST_F(PlanCommand, ExitCodesForLimitsAndBadInput) {
  const std::string d = testing::ipc("blocks/domain.pddl"), p = testing::ipc("blocks/probBLOCKS-8-0.pddl");
  CommandRun r = run("plan " + d + " " + p + " --search astar --max-expansions 3");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("limit"));
  std::ofstream(temp("broken.pddl")) << "(define (problem x) (:domain blocks)\n (:objects a) (:init (clear a b)) (:goal (clear a)))";
  r = run("plan " + d + " " + temp("broken.pddl"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("broken.pddl:2:22: predicate 'clear' has arity 1"));
  r = run("validate " + d + " " + p + " /nonexistent.plan");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(run("plan --help").code, 0);
}

}  // namespace
}  // namespace explica::planner
