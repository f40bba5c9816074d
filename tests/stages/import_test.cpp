// The import stages as pure functions (stages/import.hpp): problem ids, group ids and public
// goals from files and an observer manifest; each error a user can make, with its file:line;
// plan files matched by name, validated, and the records solve would write.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "stages/import.hpp"
#include "tests/text_files.hpp"

namespace explica::stages {
namespace {
using explica::test::slurp;

using ::testing::HasSubstr;

SourceFile ipc(const std::string& relative) {
  const std::string path = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/" + relative;
  return {"ipc/" + relative, slurp(path)};
}

std::string import_error(const SourceFile& domain, const std::vector<SourceFile>& problems, const SourceFile* manifest = nullptr,
                         ImportProblemsParameters parameters = {}) {
  try {
    import_problems(domain, problems, manifest, parameters);
  } catch (const ImportError& e) {
    return e.what();
  }
  return "no error";
}

std::string plans_error(const std::vector<formats::Problem>& problems, const std::vector<SourceFile>& plans) {
  try {
    import_plans(problems, plans);
  } catch (const ImportError& e) {
    return e.what();
  }
  return "no error";
}

const SourceFile kGripper = ipc("gripper/domain.pddl");

TEST(ImportProblems, IdsGroupsGoalsAndTextsFromTheFiles) {
  const auto r = import_problems(kGripper, {ipc("gripper/prob01.pddl"), ipc("gripper/prob02.pddl")}, nullptr, {});
  ASSERT_EQ(r.problems.size(), 2u);
  const formats::Problem& p = r.problems[0];
  EXPECT_EQ(p.problem_id, "prob01");
  EXPECT_EQ(p.group_id, "prob01");
  EXPECT_EQ(p.domain_name, "gripper-strips");
  EXPECT_EQ(p.domain_pddl, kGripper.text);
  EXPECT_EQ(p.problem_pddl, ipc("gripper/prob01.pddl").text);
  EXPECT_EQ(p.public_goal, (std::vector<std::string>{"(at ball4 roomb)", "(at ball3 roomb)", "(at ball2 roomb)", "(at ball1 roomb)"}));
  EXPECT_TRUE(p.hidden_goal.empty());
  ASSERT_EQ(p.attributes.size(), 1u);
  EXPECT_EQ(p.attributes[0].value, "prob01.pddl");
  EXPECT_EQ(r.problems[1].problem_id, "prob02");

  ImportProblemsParameters by_name;
  by_name.id_from = ProblemIdFrom::ProblemName;
  EXPECT_EQ(import_problems(kGripper, {ipc("gripper/prob01.pddl")}, nullptr, by_name).problems[0].problem_id,
            "strips-gripper-x-1");
}

TEST(ImportProblems, ManifestGivesThePublicGoalAndGroup) {
  const SourceFile manifest{"observer.json", R"json({"name": "gripper, two balls known",
  "problems": [
    {"problem_id": "prob01", "public_goal": ["(AT ball1  roomb)", "(at ball2 roomb)"], "group_id": "g"},
    {"problem_id": "prob02", "group_id": "g"}
  ]})json"};
  const auto r = import_problems(kGripper, {ipc("gripper/prob01.pddl"), ipc("gripper/prob02.pddl")}, &manifest, {});
  EXPECT_EQ(r.problems[0].public_goal, (std::vector<std::string>{"(at ball2 roomb)", "(at ball1 roomb)"}));
  EXPECT_EQ(r.problems[0].hidden_goal, (std::vector<std::string>{"(at ball4 roomb)", "(at ball3 roomb)"}));
  EXPECT_EQ(r.problems[0].group_id, "g");
  EXPECT_EQ(r.problems[1].public_goal.size(), 6u) << "no public_goal key: the whole goal stays public";
  EXPECT_EQ(r.problems[1].group_id, "g");

  const SourceFile not_in_goal{"m.json", "{\"problems\": [\n{\"problem_id\": \"prob01\",\n \"public_goal\": [\"(at ball1 rooma)\"]}]}"};
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl")}, &not_in_goal),
              HasSubstr("m.json:3: public goal atom (at ball1 rooma) of 'prob01' is not a goal atom of ipc/gripper/prob01.pddl"));
  const SourceFile unknown{"m.json", "{\"problems\": [\n{\"problem_id\": \"prob09\"}]}"};
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl")}, &unknown),
              HasSubstr("m.json:2: problem 'prob09' is not among the imported problems"));
  const SourceFile typo{"m.json", "{\"problems\": [\n{\"problem_id\": \"prob01\", \"publicgoal\": []}]}"};
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl")}, &typo), HasSubstr("m.json:2: entry 'prob01': unknown key 'publicgoal'"));
  const SourceFile broken{"m.json", "{\"problems\": [\n{\"problem_id\": }]}"};
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl")}, &broken), HasSubstr("m.json:2: not JSON"));
}

TEST(ImportProblems, EachBadFileIsAnErrorWithItsLine) {
  // A problem of another domain.
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl"), ipc("blocks/probBLOCKS-4-0.pddl")}),
              HasSubstr("ipc/blocks/probBLOCKS-4-0.pddl:"));
  SourceFile other = ipc("gripper/prob01.pddl");
  other.name = "other.pddl";
  other.text.replace(other.text.find("(:domain gripper-strips)"), 24, "(:domain grippers)");
  EXPECT_THAT(import_error(kGripper, {other}),
              HasSubstr("other.pddl:2:13: problem 'strips-gripper-x-1' is of domain 'grippers', not of 'gripper-strips'"));
  // Two files, one id.
  SourceFile copy = ipc("gripper/prob01.pddl");
  copy.name = "elsewhere/prob01.pddl";
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl"), copy}),
              HasSubstr("elsewhere/prob01.pddl:1: problem_id 'prob01' is also that of ipc/gripper/prob01.pddl:1"));
  ImportProblemsParameters by_name;
  by_name.id_from = ProblemIdFrom::ProblemName;
  SourceFile renamed = ipc("gripper/prob01.pddl");
  renamed.name = "p1-again.pddl";
  EXPECT_THAT(import_error(kGripper, {ipc("gripper/prob01.pddl"), renamed}, nullptr, by_name),
              HasSubstr("p1-again.pddl:1:18: problem_id 'strips-gripper-x-1' is also that of ipc/gripper/prob01.pddl:1:18"));
  // A syntax error.
  SourceFile broken{"broken.pddl", "(define (problem b) (:domain gripper-strips)\n (:objects rooma)\n (:init (room rooma)\n (:goal (room rooma)))"};
  EXPECT_THAT(import_error(kGripper, {broken}), HasSubstr("broken.pddl:"));
  // An undefined predicate, an undefined object, an object of the wrong type.
  SourceFile undefined{"u.pddl", "(define (problem u) (:domain gripper-strips) (:objects a)\n (:init (rom a)) (:goal (room a)))"};
  EXPECT_THAT(import_error(kGripper, {undefined}), HasSubstr("u.pddl:2:9: undefined predicate 'rom'"));
  SourceFile typed{"t.pddl", "(define (problem t) (:domain either-delivery) (:objects t1 - truck d1 - depot)\n"
                             " (:init (at t1 d1) (runway d1)) (:goal (at t1 d1)))"};
  const SourceFile delivery{"either.pddl", slurp(std::string(EXPLICA_SOURCE_DIR) + "/tests/planner/data/either/domain.pddl")};
  EXPECT_THAT(import_error(delivery, {typed}),
              HasSubstr("t.pddl:2:20: (runway d1): object 'd1' of type depot is not a airport (argument 1 of predicate 'runway')"));
  // The parser's warnings come back.
  SourceFile repeated = ipc("gripper/prob01.pddl");
  repeated.text.replace(repeated.text.find("left right)"), 11, "left right left)");
  const auto r = import_problems(kGripper, {repeated}, nullptr, {});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("warning: object 'left' declared again, identically"));
}

TEST(ImportPlans, MatchedByNameValidatedAndRecordedAsSolveDoes) {
  const auto problems = import_problems(kGripper, {ipc("gripper/prob01.pddl"), ipc("gripper/prob02.pddl")}, nullptr, {}).problems;
  const std::string plan =
      "; hand-written\n(pick ball1 rooma left)\n(pick ball2 rooma right)\n(move rooma roomb)\n(drop ball1 roomb left)\n"
      "(drop ball2 roomb right)\n(move roomb rooma)\n(pick ball3 rooma left)\n(pick ball4 rooma right)\n(move rooma roomb)\n"
      "(drop ball3 roomb left)\n(drop ball4 roomb right)\n; cost = 11 (unit cost)\n";
  const auto plans = import_plans(problems, {{"plans/prob01.2.plan", plan}, {"plans/prob01.soln", plan},
                                             {"plans/prob01.10.plan", plan}, {"plans/prob01.opt.plan", plan}});
  ASSERT_EQ(plans.size(), 4u);
  EXPECT_EQ(plans[0].plan_id, "prob01/import");
  EXPECT_EQ(plans[1].plan_id, "prob01/import.2");
  EXPECT_EQ(plans[2].plan_id, "prob01/import.10");
  EXPECT_EQ(plans[3].plan_id, "prob01/import.opt");
  EXPECT_EQ(plans[0].planner, "import:prob01.soln");
  EXPECT_EQ(plans[0].status, "solved");
  EXPECT_EQ(plans[0].cost, 11);
  EXPECT_EQ(plans[0].actions.size(), 11u);
  EXPECT_EQ(plans[0].actions[0], "(pick ball1 rooma left)");
  EXPECT_EQ(plans[0].problem.problem_id, "prob01");

  std::string wrong = plan;
  wrong.replace(wrong.find("(move rooma roomb)"), 18, "(move roomb rooma)");
  EXPECT_THAT(plans_error(problems, {{"prob01.plan", wrong}}),
              HasSubstr("prob01.plan:4: invalid plan for prob01: step 3 (move roomb rooma): precondition (at-robby roomb) "
                        "does not hold"));
  EXPECT_THAT(plans_error(problems, {{"prob01.plan", "(pick ball1 rooma left)\n"}}),
              HasSubstr("prob01.plan:1: invalid plan for prob01: goal not reached after 1 steps"));
  std::string claimed = plan;
  claimed.replace(claimed.find("cost = 11"), 9, "cost = 12");
  EXPECT_THAT(plans_error(problems, {{"prob01.plan", claimed}}), HasSubstr("prob01.plan:13: the file says cost 12, but the plan costs 11"));
  EXPECT_THAT(plans_error(problems, {{"prob07.plan", plan}}), HasSubstr("prob07.plan:1: matches no problem"));
  EXPECT_THAT(plans_error(problems, {{"prob01.txt", plan}}), HasSubstr("prob01.txt:1: not a plan file name"));
  EXPECT_THAT(plans_error(problems, {{"a/prob01.plan", plan}, {"b/prob01.soln", plan}}),
              HasSubstr("b/prob01.soln:1: plan prob01/import also comes from a/prob01.plan"));
  EXPECT_THAT(plans_error(problems, {{"prob01.plan", "(pick ball1 rooma left\n"}}), HasSubstr("prob01.plan:1:1: missing ')'"));
}

}  // namespace
}  // namespace explica::stages
