// Issue 31, the own-domain template on any PDDL domain: object roles of untyped domains and the
// permute stage renaming within them; bounded candidate searches that say which search stopped
// at which limit; the train stage refusing a corpus whose model would not fit; tasks files
// checked against the domain (FILE:LINE); the causal panel's deviations (horizon, detours); the
// domain identity a model records.
#include <gtest/gtest.h>

#include <set>

#include "formats/memory_stream.hpp"
#include "planner/object_roles.hpp"
#include "planner/pddl/model.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "stages/candidates.hpp"
#include "stages/causal_labeler.hpp"
#include "stages/domain_identity.hpp"
#include "stages/featurize.hpp"
#include "stages/permute.hpp"
#include "stages/solve.hpp"
#include "stages/task_set.hpp"
#include "stages/train.hpp"
#include "tests/stages/ipc_problems.hpp"

namespace explica::stages {
namespace {

planner::ObjectRoles roles_of(const std::string& dir, const std::string& file, bool always = false) {
  const planner::Domain d = planner::parse_domain(testing::read_ipc(dir + "/domain.pddl"), "domain.pddl");
  const planner::Problem p = planner::parse_problem(testing::read_ipc(dir + "/" + file), file, d);
  return planner::object_roles(d, p, always);
}

std::set<std::string> role_set(const planner::ObjectRoles& r, const std::string& object) {
  const auto& objects = r.objects_of.at(r.role_of.at(object));
  return {objects.begin(), objects.end()};
}

TEST(ObjectRoles, UntypedGripperHasBallsRoomsAndGrippers) {
  const auto r = roles_of("gripper", "prob01.pddl");
  EXPECT_TRUE(r.inferred);
  EXPECT_EQ(role_set(r, "ball1"), (std::set<std::string>{"ball1", "ball2", "ball3", "ball4"}));
  EXPECT_EQ(role_set(r, "rooma"), (std::set<std::string>{"rooma", "roomb"}));
  EXPECT_EQ(role_set(r, "left"), (std::set<std::string>{"left", "right"}));
  EXPECT_EQ(r.role_of.at("ball1"), "ball");
}

TEST(ObjectRoles, UntypedLogisticsTellsTrucksFromPackagesAndAirportsFromLocations) {
  const auto r = roles_of("logistics00", "probLOGISTICS-4-0.pddl");
  EXPECT_TRUE(r.inferred);
  // (at ?x ?l) takes packages, trucks and planes alike; the static type predicates tell them apart.
  EXPECT_NE(r.role_of.at("obj11"), r.role_of.at("tru1"));
  EXPECT_NE(r.role_of.at("tru1"), r.role_of.at("apn1"));
  EXPECT_NE(r.role_of.at("apt1"), r.role_of.at("pos1"));
  EXPECT_NE(r.role_of.at("pos1"), r.role_of.at("cit1"));
  EXPECT_EQ(r.role_of.at("obj11"), r.role_of.at("obj23"));
  EXPECT_EQ(r.role_of.at("tru1"), r.role_of.at("tru2"));
}

TEST(ObjectRoles, BlocksOnTheTableAndOnOthersShareOneRole) {
  // The fluent slots one parameter fills are one class, so the state a block is in does not matter.
  const auto r = roles_of("blocks", "probBLOCKS-5-0.pddl");
  EXPECT_EQ(r.objects_of.size(), 1u);
}

TEST(ObjectRoles, TypedDomainsKeepTheirTypes) {
  const auto r = roles_of("rovers", "p01.pddl");
  EXPECT_FALSE(r.inferred);
  EXPECT_EQ(r.role_of.at("waypoint0"), "waypoint");
  EXPECT_EQ(r.role_of.at("rover0"), "rover");
}

formats::LabeledPlan labeled_gripper_plan() {
  formats::Problem problem = testing::ipc_problem("gripper", "prob01.pddl");
  const planner::Task task = load_problem_task(problem);
  problem.public_goal.clear();
  for (auto g : task.goal().facts) problem.public_goal.push_back(task.fact_name(g));
  attach_task_set(problem, testing::read_ipc("gripper/domain.tasks"), "domain.tasks");
  planner::PlannerConfig config;
  const auto result = planner::solve_task(task, config);
  formats::LabeledPlan lp;
  lp.plan.plan_id = problem.problem_id + "/ff";
  lp.plan.problem = problem;
  lp.plan.status = "solved";
  lp.plan.actions = planner::operator_names(task, result.plan);
  lp.labels = causal_labels(task, result.plan, problem.public_goal, task_set_of(problem));
  return lp;
}

TEST(PermuteStage, UntypedDomainsAreRenamedWithinRolesSoTheTaskSpaceStaysTheDomains) {
  const formats::LabeledPlan source = labeled_gripper_plan();
  for (const auto roles : {PermuteRoles::automatic, PermuteRoles::types}) {
    formats::VectorSource<formats::LabeledPlan> in({source});
    formats::VectorSink<formats::LabeledPlan> out;
    PermuteParameters p;
    p.per_plan = 30;
    p.roles = roles;
    const auto summary = permute(in, out, p);
    std::set<std::string> tasks;
    for (const auto& copy : out.records) {
      for (const auto& t : task_set_of(copy.plan.problem).names) tasks.insert(t);
      // Every copy is a valid plan of its renamed problem.
      const planner::Task task = load_problem_task(copy.plan.problem);
      EXPECT_TRUE(planner::validate_plan(task, copy.plan.actions).valid) << copy.plan.plan_id;
    }
    if (roles == PermuteRoles::automatic) {
      EXPECT_NE(summary.roles.find("roles inferred"), std::string::npos) << summary.roles;
      // Only balls are renamed into balls: DELIVER-BALL1..4 and nothing else.
      EXPECT_EQ(tasks, (std::set<std::string>{"DELIVER-BALL1", "DELIVER-BALL2", "DELIVER-BALL3", "DELIVER-BALL4"}));
    } else {
      EXPECT_GT(tasks.size(), 4u) << "renaming within PDDL types (all `object`) mixes balls, rooms and grippers";
    }
  }
}

TEST(CandidatesStage, ASearchAtItsLimitIsSkippedWithAWarningNamingProblemSearchAndLimit) {
  CandidatesParameters p;
  p.count = 4;
  p.threads = 1;
  p.searches = {"astar", "ff"};
  p.limits.max_expansions = 3;  // A* cannot solve gripper prob01 in 3 expansions; FF's EHC can
  formats::VectorSource<formats::Problem> source({testing::ipc_problem("gripper", "prob01.pddl")});
  formats::VectorSink<formats::Plan> sink;
  std::vector<std::string> warnings;
  const auto summary = candidates(source, sink, p, [&](const CandidateSet& set, const CandidatesSummary&) {
    warnings.insert(warnings.end(), set.warnings.begin(), set.warnings.end());
  });
  // A* stops at the limit (FF's EHC may too): one warning per search, naming problem and limit.
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("gripper-prob01.pddl"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("astar-lmcut"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("max_expansions = 3"), std::string::npos) << warnings[0];
  EXPECT_EQ(summary.limited, warnings.size());
  ASSERT_FALSE(sink.records.empty());
  (void)summary;
  std::string searches;
  for (const auto& kv : sink.records.front().problem.attributes)
    if (kv.key == kCandidateSearchesAttribute) searches = kv.value;
  // A* tried once (round 0) and never again on this problem; the record says so.
  EXPECT_NE(searches.find("astar-lmcut: limit max_expansions = 3"), std::string::npos) << searches;
  EXPECT_EQ(searches.find("astar-lmcut tie="), std::string::npos) << searches;
}

TEST(CandidatesStage, AProblemNoSearchSolvesWithinTheLimitsIsCounted) {
  CandidatesParameters p;
  p.count = 2;
  p.threads = 1;
  p.searches = {"astar"};
  p.detours = false;
  p.limits.max_expansions = 2;
  formats::VectorSource<formats::Problem> source({testing::ipc_problem("gripper", "prob01.pddl")});
  formats::VectorSink<formats::Plan> sink;
  const auto summary = candidates(source, sink, p);
  EXPECT_EQ(summary.unsolved, 1u);
  ASSERT_EQ(sink.records.size(), 1u);
  EXPECT_EQ(sink.records[0].status, "limit");
}

TEST(SolveStage, APlanStoppedAtALimitNamesTheLimit) {
  SolveParameters p;
  p.search = "astar";
  p.limits.max_evaluations = 5;
  const formats::Plan plan = solve_problem(testing::ipc_problem("gripper", "prob01.pddl"), p);
  EXPECT_EQ(plan.status, "limit");
  std::string limit;
  for (const auto& kv : plan.problem.attributes)
    if (kv.key == kSearchLimitAttribute) limit = kv.value;
  EXPECT_EQ(limit, "max_evaluations = 5");
}

TEST(TrainStage, ACorpusWhoseModelWouldNotFitIsRefusedNamingTheSetting) {
  formats::LabeledPlan lp = labeled_gripper_plan();
  FeaturizeParameters f;
  f.templates = FeatureTemplates::parse("action,state");
  formats::VectorSource<formats::LabeledPlan> plans({lp});
  formats::VectorSink<formats::FeatureSequence> sequences;
  featurize(plans, sequences, f);
  // The sequence records its domain.
  EXPECT_TRUE(model_domain(sequences.records.at(0).attributes).has_value());
  crf::TrainerOptions options;
  options.max_iterations = 5;
  formats::VectorSource<formats::FeatureSequence> in(sequences.records);
  try {
    train(in, options, nullptr, TrainBounds{1e-9, 0});
    FAIL() << "not refused";
  } catch (const TrainingTooLarge& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("max_minutes"), std::string::npos) << what;
    EXPECT_NE(what.find("labels"), std::string::npos) << what;
  }
  // Within the bounds it trains, and the model records the domain.
  formats::VectorSource<formats::FeatureSequence> again(sequences.records);
  const auto result = train(again, options, nullptr, TrainBounds{60, 4096});
  const auto domain = model_domain(result.provenance);
  ASSERT_TRUE(domain.has_value());
  EXPECT_EQ(domain->name, "gripper-strips");
}

std::string task_error(const std::string& text, const std::string& dir = "gripper") {
  try {
    const TaskSet set = parse_task_set(text, "my.tasks");
    check_task_set(set, planner::parse_domain(testing::read_ipc(dir + "/domain.pddl"), "domain.pddl"));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TaskSet, LinesThatCannotMatchTheDomainAreErrorsAtTheirLine) {
  EXPECT_EQ(task_error("task DELIVER-$1: at * *\n"), "");
  const std::string unknown = task_error("# tasks\ntask DELIVER-$1: deliverd * *\n");
  EXPECT_EQ(unknown.rfind("my.tasks:2: ", 0), 0u) << unknown;
  EXPECT_NE(unknown.find("'deliverd'"), std::string::npos) << unknown;
  const std::string arity = task_error("task DELIVER-$1: at * * *\n");
  EXPECT_EQ(arity.rfind("my.tasks:1: ", 0), 0u) << arity;
  EXPECT_NE(arity.find("takes 2"), std::string::npos) << arity;
  const std::string beyond = task_error("task A: free *\ntask DELIVER-$3: at * *\n");
  EXPECT_EQ(beyond.rfind("my.tasks:2: ", 0), 0u) << beyond;
  EXPECT_NE(beyond.find("$3"), std::string::npos) << beyond;
  const std::string zero = task_error("task DELIVER-$0: at * *\n");
  EXPECT_EQ(zero.rfind("my.tasks:1: ", 0), 0u) << zero;
  EXPECT_NE(zero.find("$0"), std::string::npos) << zero;
  const std::string empty = task_error("task : at * *\n");
  EXPECT_EQ(empty.rfind("my.tasks:1: ", 0), 0u) << empty;
}

TEST(CausalPanel, AShortHorizonAndDetoursMakeActionsInexplicable) {
  formats::Problem problem = testing::ipc_problem("gripper", "prob01.pddl");
  const planner::Task task = load_problem_task(problem);
  std::vector<std::string> goal;
  for (auto g : task.goal().facts) goal.push_back(task.fact_name(g));
  const TaskSet tasks = [&] {
    TaskSet t = parse_task_set("task DELIVER-$1: at * *", "t");
    t.resolve(goal);
    return t;
  }();
  // A pick put straight back (undone before use), then a delivery: move there, drop, ...
  const std::vector<std::string> steps = {"(pick ball1 rooma left)", "(drop ball1 rooma left)", "(pick ball1 rooma left)",
                                          "(move rooma roomb)",      "(drop ball1 roomb left)"};
  const auto v = planner::validate_plan(task, steps);
  ASSERT_EQ(v.operators.size(), steps.size()) << v.reason;
  const CausalReading r = causal_reading(task, v.operators, goal, tasks);
  EXPECT_TRUE(r.detour[0] && r.detour[1]) << "picked and put back";
  // The second pick closes a loop too (s_1 == s_3: put down, picked up again), so it counts as a
  // detour step as well; the move and the last drop do not.
  EXPECT_FALSE(r.detour[3] || r.detour[4]);
  EXPECT_EQ(r.distance[4], 1u);  // the drop achieves the goal atom
  EXPECT_EQ(r.distance[2], 2u);  // the pick, through the drop
  // The causal labeler alone explains the first pick (its effect is used by the drop right after).
  EXPECT_FALSE(r.labels[1].current.empty());
  const auto detours = deviated_labels(r, 0, true);
  EXPECT_TRUE(detours[1].current.empty() && detours[2].current.empty());
  EXPECT_TRUE(detours[0].next.empty()) << "START's next follows a_1's deviated label";
  const auto horizon = deviated_labels(r, 1, false);
  EXPECT_TRUE(horizon[3].current.empty()) << "the pick is two links from the goal";
  EXPECT_FALSE(horizon[5].current.empty());
}

TEST(CausalPanel, TurningToAnotherTaskBeforeTheFirstIsDoneIsASwitch) {
  formats::Problem problem = testing::ipc_problem("gripper", "prob01.pddl");
  const planner::Task task = load_problem_task(problem);
  std::vector<std::string> goal;
  for (auto g : task.goal().facts) goal.push_back(task.fact_name(g));
  TaskSet tasks = parse_task_set("task DELIVER-$1: at * *", "t");
  tasks.resolve(goal);
  const std::vector<std::string> steps = {"(pick ball1 rooma left)", "(pick ball2 rooma right)", "(move rooma roomb)",
                                          "(drop ball1 roomb left)", "(drop ball2 roomb right)"};
  const auto v = planner::validate_plan(task, steps);
  ASSERT_EQ(v.operators.size(), steps.size()) << v.reason;
  const CausalReading r = causal_reading(task, v.operators, goal, tasks);
  EXPECT_EQ(r.switched, (std::vector<char>{0, 1, 0, 0, 0})) << "ball 2 picked while ball 1 is on its way";
  const auto one_at_a_time = deviated_labels(r, 0, false, true);
  EXPECT_TRUE(one_at_a_time[2].current.empty());
  EXPECT_EQ(one_at_a_time[5].current, (std::vector<std::string>{"DELIVER-BALL2"})) << "ball 1 is done: ball 2 is the task now";
}

TEST(DomainIdentity, AnotherDomainIsAMismatchAndAReformattedFileIsNot) {
  const auto gripper = domain_identity(testing::read_ipc("gripper/domain.pddl"), "g");
  const auto rovers = domain_identity(testing::read_ipc("rovers/domain.pddl"), "r");
  const auto why = domain_mismatch(gripper, rovers);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("gripper"), std::string::npos);
  EXPECT_NE(why->find("rover"), std::string::npos);
  std::string note;
  EXPECT_FALSE(domain_mismatch(gripper, domain_identity(testing::read_ipc("gripper/domain.pddl") + "\n; edited\n", "g2"), &note));
  EXPECT_FALSE(note.empty());
}

}  // namespace
}  // namespace explica::stages
