// `explica plan` and `explica validate` on inputs a user gets wrong, as the user sees them: the
// message names the file (and line:column), the exit code is 2 for bad input and 1 for a reached
// grounding limit, and nothing crashes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "tests/pipelines/command_runner.hpp"

namespace explica::planner {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class PlanInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("explica-plan-inputs-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

const char* kDomain =
    "(define (domain move) (:requirements :typing) (:types room)\n"
    " (:predicates (at ?r - room) (door ?a ?b - room))\n"
    " (:action go :parameters (?a ?b - room) :precondition (and (at ?a) (door ?a ?b)) :effect (and (not (at ?a)) (at ?b))))\n";
const char* kProblem =
    "(define (problem p) (:domain move) (:objects hall kitchen - room)\n"
    " (:init (at hall) (door hall kitchen)) (:goal (at kitchen)))\n";

TEST_F(PlanInputs, FolderAndMissingFilesSayWhy) {
  const std::string d = write("domain.pddl", kDomain), p = write("p.pddl", kProblem), plan = write("ok.plan", "(go hall kitchen)\n");
  auto r = test::run_explica("plan " + path("") + " " + p);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(": is a folder"));
  EXPECT_THAT(r.output, Not(HasSubstr("expected '('")));
  r = test::run_explica("plan " + d + " " + path("missing.pddl"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("missing.pddl: cannot read: No such file or directory"));
  r = test::run_explica("validate " + d + " " + p + " " + path("none.plan"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("none.plan: cannot read: No such file or directory"));
  r = test::run_explica("validate " + d + " " + p + " " + path(""));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(": is a folder"));
  EXPECT_EQ(test::run_explica("validate " + d + " " + p + " " + plan).exit_code, 0);
}

TEST_F(PlanInputs, DeepNestingAndNulByteAreCleanErrors) {
  const std::string p = write("p.pddl", kProblem);
  const std::string deep = write("deep.pddl", "(define (domain move)\n (:predicates (p))\n (:action a :parameters () :precondition " +
                                                  std::string(200000, '(') + std::string(200000, ')') + " :effect (p)))\n");
  auto r = test::run_explica("plan " + deep + " " + p);
  EXPECT_EQ(r.exit_code, 2) << r.output.substr(0, 500);
  EXPECT_THAT(r.output, HasSubstr("deep.pddl:3:"));
  EXPECT_THAT(r.output, HasSubstr("nesting deeper than 256"));
  std::string with_nul = kDomain;
  with_nul[with_nul.find("(at ?r")] = '\0';
  const std::string nul = write("nul.pddl", with_nul);
  r = test::run_explica("plan " + nul + " " + p);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("nul.pddl:2:15: NUL byte (0x00)"));
}

TEST_F(PlanInputs, RepeatedIdenticalPredicateWarnsAndPlansConflictingIsRefused) {
  std::string repeated = kDomain;
  repeated.insert(repeated.find("(door ?a"), "(at ?x - room) ");
  const std::string d = write("repeated.pddl", repeated), p = write("p.pddl", kProblem);
  auto r = test::run_explica("plan " + d + " " + p);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("repeated.pddl:2:30: warning: predicate 'at' declared again, identically (first at "));
  EXPECT_THAT(r.output, HasSubstr("repeated.pddl:2:15); the repeat is ignored"));
  EXPECT_THAT(r.output, HasSubstr("(go hall kitchen)"));
  std::string conflicting = kDomain;
  conflicting.insert(conflicting.find("(door ?a"), "(at ?x ?y - room) ");
  r = test::run_explica("plan " + write("conflicting.pddl", conflicting) + " " + p);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("conflicting.pddl:2:30: predicate 'at' declared again with parameters (room room)"));
}

TEST_F(PlanInputs, BadPlanFileLinesNameTheLine) {
  const std::string d = write("domain.pddl", kDomain), p = write("p.pddl", kProblem);
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {"; ok\n(go hall kitchen\n", "bad.plan:2:1: missing ')'"},
           {"()\n", "bad.plan:1:1: empty step '()'"},
           {"(go hall kitchen) garbage\n", "bad.plan:1:19: unexpected text after the step"},
           {"\x7f" "ELF\x01\x01\n", "bad.plan:1:1: control byte (0x7f)"}}) {
    auto r = test::run_explica("validate " + d + " " + p + " " + write("bad.plan", text));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(expected));
  }
}

TEST_F(PlanInputs, GroundingPastTheMemoryLimitStopsWithExitOne) {
  // 50 objects, an action over three of them: 125,000 operators, far above 1 MB of tables.
  std::string objects;
  for (int k = 0; k < 50; ++k) objects += " o" + std::to_string(k);
  const std::string d = write("wide.pddl",
                              "(define (domain wide) (:predicates (p ?x ?y ?z) (q))\n"
                              " (:action a :parameters (?x ?y ?z) :effect (p ?x ?y ?z)))\n");
  const std::string p = write("w.pddl", "(define (problem w) (:domain wide) (:objects" + objects + ") (:goal (q)))\n");
  auto r = test::run_explica("plan --memory-limit 1 " + d + " " + p);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("grounding needs more than 1 MB (facts "));
  EXPECT_THAT(r.output, HasSubstr("so far); raise --memory-limit"));
  r = test::run_explica("validate --memory-limit 1 " + d + " " + p + " " + write("empty.plan", ""));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("grounding needs more than 1 MB"));
}

}  // namespace
}  // namespace explica::planner
