// The domain-independent simulated human (stages/causal_labeler.hpp), the task sets it reads
// (stages/task_set.hpp) and the panel over it, on IPC gripper and elevators: domains explica has
// no rules for.  Plans are hand-written (checked by hand below) or made by the planner.
#include "stages/causal_labeler.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "formats/memory_stream.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "stages/label.hpp"
#include "stages/permute.hpp"
#include "stages/solve.hpp"
#include "stages/task_set.hpp"
#include "tests/stages/ipc_problems.hpp"

namespace explica::stages {
namespace {

using testing::ipc_problem;
using testing::read_ipc;

formats::Plan plan_of(formats::Problem problem, std::vector<std::string> actions) {
  formats::Plan plan;
  plan.plan_id = problem.problem_id + "/hand";
  plan.problem = std::move(problem);
  plan.status = "solved";
  plan.actions = std::move(actions);
  return plan;
}

using Labels = std::vector<std::vector<std::string>>;
Labels currents(const std::vector<formats::StepLabel>& labels) {
  Labels out;
  for (const auto& l : labels) out.push_back(l.current);
  return out;
}
Labels nexts(const std::vector<formats::StepLabel>& labels) {
  Labels out;
  for (const auto& l : labels) out.push_back(l.next);
  return out;
}

const std::vector<std::string> kTwoBalls = {"(at ball1 roomb)", "(at ball2 roomb)"};
const std::string kBallTasks = "task B1: at ball1 *\ntask B2: at ball2 *\n";

TEST(TaskSet, ParsesPatternsTemplatesAndLabelsKind) {
  const TaskSet t = parse_task_set("# comment\ntask B1: at ball1 *   # trailing\n\ntask B2: (at ball2 ?r)\nlabels: sets\n",
                                   "g.tasks");
  EXPECT_EQ(t.names, (std::vector<std::string>{"B1", "B2"}));
  EXPECT_TRUE(t.sets);
  EXPECT_EQ(t.task_name_of_atom("(at ball2 roomb)"), "B2");
  EXPECT_EQ(t.task_name_of_atom("(AT Ball1 roomb)"), "B1");
  EXPECT_EQ(t.task_of_atom("(at ball3 roomb)"), TaskSet::npos);

  TaskSet g = parse_task_set(read_ipc("gripper/domain.tasks"), "domain.tasks");
  g.resolve({"(at ball3 roomb)", "(at ball1 roomb)"});
  EXPECT_EQ(g.names, (std::vector<std::string>{"DELIVER-BALL3", "DELIVER-BALL1"}));

  try {
    parse_task_set("task A: at\ntask B+C: at\n", "bad.tasks");
    FAIL() << "a task name with '+' was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.tasks:2:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_task_set("labels: maybe\ntask A: at\n", "x"), std::invalid_argument);
  EXPECT_THROW(parse_task_set("tsk A: at\n", "x"), std::invalid_argument);
}

TEST(TaskSet, DefaultIsOneTaskPerGoalPredicate) {
  auto problem = ipc_problem("elevators-opt08-strips", "p01.pddl", {"(passenger-at p0 n4)", "(passenger-at p1 n6)"});
  EXPECT_EQ(task_set_of(problem).names, std::vector<std::string>{"PASSENGER-AT"});
  attach_task_set(problem, read_ipc("elevators-opt08-strips/domain.tasks"), "domain.tasks");
  EXPECT_EQ(task_set_of(problem).names, (std::vector<std::string>{"SERVE-P0", "SERVE-P1"}));
}

TEST(CausalLabeler, GripperHandCheckedPlan) {
  auto problem = ipc_problem("gripper", "prob01.pddl", kTwoBalls);
  attach_task_set(problem, kBallTasks, "test");
  const planner::Task task = load_problem_task(problem);
  const auto plan = plan_of(problem, {"(pick ball1 rooma left)", "(pick ball2 rooma right)", "(move rooma roomb)",
                                      "(drop ball1 roomb left)", "(drop ball2 roomb right)"});
  const auto labels = causal_labels(task, plan, task_set_of(plan.problem));
  // pick ball1: carry -> drop ball1 -> goal (distance 2).  The move feeds both drops at distance
  // 2: the earlier achiever (drop ball1, step 4) wins.  Each drop achieves its ball's atom.
  EXPECT_EQ(currents(labels), (Labels{{"START"}, {"B1"}, {"B2"}, {"B1"}, {"B1"}, {"B2"}}));
  // Next = the next action's current; the last action's next is ∅.
  EXPECT_EQ(nexts(labels), (Labels{{"B1"}, {"B2"}, {"B1"}, {"B1"}, {"B2"}, {}}));

  // Labels as sets: the move serves both balls equally directly.
  auto sets = problem;
  attach_task_set(sets, kBallTasks + "labels: sets\n", "test");
  const auto set_labels = causal_labels(task, plan_of(sets, plan.actions), task_set_of(sets));
  EXPECT_EQ(set_labels[3].current, (std::vector<std::string>{"B1", "B2"}));
  EXPECT_EQ(set_labels[1].current, std::vector<std::string>{"B1"});
}

// Tasks made from objects (DELIVER-$1) follow their objects when permute renames them: a renamed
// copy's labels are exactly the causal labels of the copy itself (renaming commutes with
// labeling), never a task of another object or one outside the copy's set.
TEST(CausalLabeler, PermutedCopiesOfObjectTasksAreLabeledAsThemselves) {
  auto problem = ipc_problem("gripper", "prob01.pddl", kTwoBalls);
  attach_task_set(problem, "task DELIVER-$1: at * *\n", "test");
  const planner::Task task = load_problem_task(problem);
  formats::LabeledPlan labeled;
  labeled.plan = plan_of(problem, {"(pick ball1 rooma left)", "(pick ball2 rooma right)", "(move rooma roomb)",
                                   "(drop ball1 roomb left)", "(drop ball2 roomb right)"});
  labeled.labels = causal_labels(task, labeled.plan, task_set_of(labeled.plan.problem));
  labeled.labeler = "causal";
  ASSERT_EQ(labeled.labels[1].current, std::vector<std::string>{"DELIVER-BALL1"});
  formats::VectorSource<formats::LabeledPlan> in({labeled});
  formats::VectorSink<formats::LabeledPlan> out;
  permute(in, out, {.per_plan = 12, .seed = 3, .keep_original = false});
  ASSERT_GE(out.records.size(), 6u);
  std::size_t renamed_tasks = 0;
  for (const auto& copy : out.records) {
    const planner::Task copy_task = load_problem_task(copy.plan.problem);
    const auto expected = causal_labels(copy_task, copy.plan, task_set_of(copy.plan.problem));
    EXPECT_EQ(currents(copy.labels), currents(expected)) << copy.plan.plan_id;
    EXPECT_EQ(nexts(copy.labels), nexts(expected)) << copy.plan.plan_id;
    renamed_tasks += copy.labels[1].current != labeled.labels[1].current;
  }
  EXPECT_GT(renamed_tasks, 0u) << "no copy renamed ball1";
}

TEST(CausalLabeler, DetourAndHiddenGoalActionsAreEmpty) {
  auto problem = ipc_problem("gripper", "prob01.pddl", kTwoBalls);
  attach_task_set(problem, kBallTasks, "test");
  const planner::Task task = load_problem_task(problem);
  // ball3 picked and dropped back (the right gripper, never used again): it serves nothing of G.
  const auto plan = plan_of(problem, {"(pick ball3 rooma right)", "(drop ball3 rooma right)",
                                      "(pick ball1 rooma left)", "(move rooma roomb)", "(drop ball1 roomb left)"});
  const auto labels = causal_labels(task, plan, task_set_of(plan.problem));
  EXPECT_EQ(currents(labels), (Labels{{"START"}, {}, {}, {"B1"}, {"B1"}, {"B1"}}));
  EXPECT_EQ(labels[0].next, std::vector<std::string>{});  // a_1 is ∅, so is START's next

  // ball3 carried over too, though only balls 1 and 2 are public: its pick and drop are ∅, the
  // shared move is not.
  const auto hidden = plan_of(problem, {"(pick ball1 rooma left)", "(pick ball3 rooma right)", "(move rooma roomb)",
                                        "(drop ball1 roomb left)", "(drop ball3 roomb right)"});
  EXPECT_EQ(currents(causal_labels(task, hidden, task_set_of(hidden.problem))),
            (Labels{{"START"}, {"B1"}, {}, {"B1"}, {"B1"}, {}}));

  // An inapplicable plan is an error naming the plan and the step.
  const auto broken = plan_of(problem, {"(drop ball1 roomb left)"});
  try {
    causal_labels(task, broken, task_set_of(broken.problem));
    FAIL() << "an inapplicable plan was labeled";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gripper-prob01.pddl/hand"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("step 1"), std::string::npos) << e.what();
  }
}

// Planner-made plans of gripper and elevators for the robot's goal G' with a smaller public goal.
std::vector<formats::Plan> solved_plans() {
  std::vector<formats::Plan> plans;
  auto g = ipc_problem("gripper", "prob02.pddl", {"(at ball1 roomb)", "(at ball2 roomb)", "(at ball3 roomb)"});
  attach_task_set(g, read_ipc("gripper/domain.tasks"), "gripper/domain.tasks");
  auto e = ipc_problem("elevators-opt08-strips", "p01.pddl", {"(passenger-at p0 n4)", "(passenger-at p1 n6)"});
  attach_task_set(e, read_ipc("elevators-opt08-strips/domain.tasks"), "elevators/domain.tasks");
  for (const auto* p : {&g, &e}) {
    SolveParameters s;
    s.search = "ff";
    auto plan = solve_problem(*p, s);
    EXPECT_EQ(plan.status, "solved");
    plans.push_back(std::move(plan));
  }
  return plans;
}

TEST(CausalLabeler, PlannerPlansGetTheTasksOfTheGoalAtomsTheyAchieve) {
  std::size_t empty_total = 0;
  for (const auto& plan : solved_plans()) {
    const planner::Task task = load_problem_task(plan.problem);
    const TaskSet tasks = task_set_of(plan.problem);
    const auto labels = causal_labels(task, plan, tasks);
    ASSERT_EQ(labels.size(), plan.actions.size() + 1);
    const auto v = planner::validate_plan(task, plan.actions);
    ASSERT_TRUE(v.valid) << v.reason;
    const planner::Goal goal = task.make_goal(plan.problem.public_goal);
    std::size_t achievers = 0, empty = 0;
    for (std::size_t i = 0; i < plan.actions.size(); ++i) {
      const auto& current = labels[i + 1].current;
      EXPECT_LE(current.size(), 1u);
      if (current.empty()) ++empty;
      else EXPECT_TRUE(tasks.contains(current[0])) << current[0];
      // A step that makes a public goal atom true for good is labeled with that atom's task.
      std::vector<std::string> achieved;
      for (auto f : task.op(v.operators[i]).add)
        if (std::find(goal.facts.begin(), goal.facts.end(), f) != goal.facts.end())
          achieved.push_back(tasks.task_name_of_atom(task.fact_name(f)));
      if (achieved.empty()) continue;
      bool kept = true;  // ... unless a later step deletes it (then it is not the last achiever)
      planner::State s = task.initial_state();
      for (std::size_t j = 0; j < plan.actions.size(); ++j) s = task.successor(v.operators[j], s);
      for (auto f : task.op(v.operators[i]).add)
        if (std::find(goal.facts.begin(), goal.facts.end(), f) != goal.facts.end()) kept = kept && s.test(f);
      if (!kept) continue;
      ++achievers;
      ASSERT_EQ(current.size(), 1u) << plan.actions[i];
      EXPECT_NE(std::find(achieved.begin(), achieved.end(), current[0]), achieved.end()) << plan.actions[i];
    }
    EXPECT_GT(achievers, 0u) << plan.plan_id;
    empty_total += empty;
    // Deterministic: the same labels again.
    const auto again = causal_labels(task, plan, tasks);
    EXPECT_EQ(currents(again), currents(labels));
    EXPECT_EQ(nexts(again), nexts(labels));
  }
  // The robot's goal G' has atoms the watcher does not know: some actions serve only them (in
  // elevators; in gripper the drop of a hidden ball frees the gripper a public ball's pick then
  // uses, so the causal chains explain every action of FF's plan).
  EXPECT_GT(empty_total, 0u);
}

std::vector<formats::LabeledPlan> run_label(const LabelParameters& parameters, const std::vector<formats::Plan>& plans) {
  formats::VectorSource<formats::Plan> source(plans);
  formats::VectorSink<formats::LabeledPlan> sink;
  label(source, sink, parameters);
  return sink.records;
}

TEST(CausalLabeler, LabelStageRunsItDeterministicallyOnAnyThreadCount) {
  const auto plans = solved_plans();
  LabelParameters p;
  p.labeler = "causal";
  p.threads = 1;
  const auto one = run_label(p, plans);
  p.threads = 2;
  const auto two = run_label(p, plans);
  ASSERT_EQ(one.size(), plans.size());
  ASSERT_EQ(two.size(), plans.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].labeler, "causal");
    EXPECT_EQ(currents(one[k].labels), currents(two[k].labels));
    EXPECT_EQ(nexts(one[k].labels), nexts(two[k].labels));
  }
  // A tasks text given to the stage replaces the problems' own and travels on the records.
  p.tasks = "task ANY: * \n";
  p.tasks_source = "any.tasks";
  const auto any = run_label(p, plans);
  EXPECT_EQ(task_set_of(any[0].plan.problem).names, std::vector<std::string>{"ANY"});
  for (const auto& l : any[0].labels)
    EXPECT_TRUE(l.current.empty() || l.current == std::vector<std::string>{"ANY"} ||
                l.current == std::vector<std::string>{"START"});
}

TEST(CausalLabeler, PanelOverItDisagreesWithNoiseAndAgreesWithout) {
  const auto plans = solved_plans();
  LabelParameters p;
  p.labeler = "panel";
  p.panel = parse_panel_parameters(3, 7, "0.2", "0.1", "grid,grid,straight", "optimal", "none", "each");
  const auto noisy = run_label(p, plans);
  ASSERT_EQ(noisy.size(), 3 * plans.size());  // one record per annotator
  formats::VectorSource<formats::Plan> source(plans);
  formats::VectorSink<formats::LabeledPlan> sink;
  const auto summary = label(source, sink, p);
  EXPECT_GT(summary.agreement.pair.disagreement(), 0.0);
  EXPECT_LT(summary.agreement.pair.kappa(), 1.0);
  // Noise draws from the plan's own task set.
  for (const auto& record : noisy) {
    const TaskSet tasks = task_set_of(record.plan.problem);
    for (std::size_t i = 1; i < record.labels.size(); ++i)
      for (const auto& t : record.labels[i].current) EXPECT_TRUE(tasks.contains(t)) << t;
  }

  // Without noise and lapses every annotator writes the causal labels.
  p.panel = parse_panel_parameters(3, 7, "0", "0", "grid", "optimal", "none", "majority");
  const auto clean = run_label(p, plans);
  LabelParameters causal;
  causal.labeler = "causal";
  const auto exact = run_label(causal, plans);
  ASSERT_EQ(clean.size(), exact.size());
  for (std::size_t k = 0; k < clean.size(); ++k) {
    EXPECT_EQ(currents(clean[k].labels), currents(exact[k].labels));
    EXPECT_EQ(nexts(clean[k].labels), nexts(exact[k].labels));
  }
  // The same seed, the same labels.
  p.panel = parse_panel_parameters(3, 7, "0.2", "0.1", "grid", "optimal", "none", "each");
  const auto a = run_label(p, plans), b = run_label(p, plans);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(currents(a[k].labels), currents(b[k].labels));
  EXPECT_THROW(parse_panel_parameters(3, 7, "0.2", "0", "grid", "optimal", "none", "each", "oracle"),
               std::invalid_argument);
}

}  // namespace
}  // namespace explica::stages
