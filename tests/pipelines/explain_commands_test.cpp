// `explica plan --search ff-expd` and `explica explain` as a user runs them (issue 22, item 6):
// FF-EXPD on a rover task with the model the quickstart pipeline trains prints a plan that
// `explica validate` accepts, with θ and β of it and of plain FF's plan; `explain --json` gives
// one entry per action with the model's labels and their probabilities, θ and β the same as
// `plan` printed; on a hand-checked gripper plan the causal links are right and the detour is
// the action that supports no goal; bad inputs exit 2 naming the file and line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <fstream>
#include <regex>
#include <sstream>
#include <tuple>

#include "formats/json_view.hpp"
#include "formats/record_file_stream.hpp"
#include "pipelines/serve/labeling_service.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "stages/explanation.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;
using formats::Json;
using ::testing::HasSubstr;

std::string gripper(const std::string& file) { return std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/" + file; }

void write(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// prob01 with a detour at the end: the last move goes back to rooma for nothing.
const char* kGripperPlan =
    "(pick ball1 rooma left)\n(pick ball2 rooma right)\n(move rooma roomb)\n(drop ball1 roomb left)\n"
    "(drop ball2 roomb right)\n(move roomb rooma)\n(pick ball3 rooma left)\n(pick ball4 rooma right)\n"
    "(move rooma roomb)\n(drop ball3 roomb left)\n(drop ball4 roomb right)\n(move roomb rooma)\n";

// "name plan: length L, cost C, theta T, beta B" from plan's stderr.
std::pair<std::string, std::string> measures_of(const std::string& output, const std::string& name) {
  const std::regex line(name + " plan: length \\d+, cost \\d+, theta ([0-9.]+), beta ([0-9.]+)");
  std::smatch m;
  if (!std::regex_search(output, m, line)) return {};
  return {m[1].str(), m[2].str()};
}

// The quickstart pipeline's model, trained once for the suite (a few seconds in Release on an idle machine).
class ExplicablePlanning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = fs::temp_directory_path() / ("explica-ffexpd-" + std::to_string(::getpid()));
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    // Under the sanitizers (several times slower) a smaller corpus: the test needs a model, not a good one.
    const std::string smaller = std::getenv("EXPLICA_SANITIZE_BUILD")
                                    ? " --set train_problems.count=40 --set test_problems.count=5"
                                    : "";
    const auto r = test::run_explica("run " + std::string(EXPLICA_SOURCE_DIR) + "/pipelines/quickstart.toml --out " +
                                     (folder_ / "quickstart").string() + " --cache " + (folder_ / "cache").string() +
                                     smaller);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    model_ = (folder_ / "quickstart" / "model.rec").string();
    ASSERT_TRUE(fs::exists(model_)) << r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(folder_); }

  // A generated rover task as PDDL files, and its public goal G as --public-goal flags.
  std::string rover_task(const fs::path& dir, std::string& flags) {
    const auto problems = (dir / "problems.rec").string();
    EXPECT_EQ(test::run_explica("generate --count 1 --seed 7 --max-hidden 2 -o " + problems).exit_code, 0);
    const Json problem = Json::parse(test::shell_stdout(std::string(EXPLICA_BINARY) + " records cat " + problems));
    write(dir / "domain.pddl", problem.at("domain_pddl").get<std::string>());
    write(dir / "problem.pddl", problem.at("problem_pddl").get<std::string>());
    for (const auto& atom : problem.at("public_goal")) flags += " --public-goal '" + atom.get<std::string>() + "'";
    EXPECT_FALSE(problem.at("hidden_goal").empty());
    return (dir / "domain.pddl").string() + " " + (dir / "problem.pddl").string();
  }

  static fs::path folder_;
  static std::string model_;
  test::ScratchDirectory scratch{"explica-explain"};
};
fs::path ExplicablePlanning::folder_;
std::string ExplicablePlanning::model_;

TEST_F(ExplicablePlanning, FfExpdOnARoverTaskPrintsAValidPlanWithThetaAndBetaBesideFfs) {
  std::string goal;
  const std::string task = rover_task(scratch.path(), goal);
  const std::string plan = (scratch.path() / "expd.plan").string();
  const auto r = test::run_explica("plan " + task + " --search ff-expd --model " + model_ + goal + " -o " + plan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto expd = measures_of(r.output, "ff-expd-theta-a1"), ff = measures_of(r.output, "ff");
  EXPECT_FALSE(expd.first.empty()) << r.output;
  EXPECT_FALSE(ff.first.empty()) << r.output;
  EXPECT_THAT(r.output, HasSubstr("public goal G: "));
  const auto v = test::run_explica("validate " + task + " " + plan);
  EXPECT_EQ(v.exit_code, 0) << v.output;
  // On stdout, without -o: the IPC plan, as `plan` prints it.
  const std::string out = test::shell_stdout(std::string(EXPLICA_BINARY) + " plan " + task + " --search ff-expd --model " +
                                             model_ + goal);
  std::ifstream written(plan);
  EXPECT_EQ(out, std::string(std::istreambuf_iterator<char>(written), {}));
  EXPECT_THAT(out, HasSubstr("; cost = "));

  // explain --json: one entry per action, the model's labels with probabilities, θ and β equal
  // to what plan printed for the same plan and G.
  const std::string json = test::shell_stdout(std::string(EXPLICA_BINARY) + " explain " + task + " " + plan +
                                              " --model " + model_ + goal + " --json");
  const Json e = Json::parse(json);
  std::size_t steps = 0;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] == '(') ++steps;
  ASSERT_EQ(e.at("actions").size(), steps);
  EXPECT_EQ(e.at("steps"), steps);
  char theta[32], beta[32];
  std::snprintf(theta, sizeof theta, "%.4f", e.at("model").at("theta").get<double>());
  std::snprintf(beta, sizeof beta, "%.4f", e.at("model").at("beta").get<double>());
  EXPECT_EQ(theta, expd.first);
  EXPECT_EQ(beta, expd.second);
  for (const Json& a : e.at("actions")) {
    const Json& l = a.at("labels");
    for (const char* p : {"current_probability", "next_probability", "empty_probability"}) {
      EXPECT_GE(l.at(p).get<double>(), 0.0) << p;
      EXPECT_LE(l.at(p).get<double>(), 1.0 + 1e-9) << p;
    }
    EXPECT_TRUE(l.at("current").is_array());
    EXPECT_TRUE(l.at("next").is_array());
    EXPECT_TRUE(a.at("needs").is_array());
  }
  // The text for a person: the same facts, aligned.
  const auto text = test::run_explica("explain " + task + " " + plan + " --model " + model_);
  EXPECT_EQ(text.exit_code, 0) << text.output;
  EXPECT_THAT(text.output, HasSubstr("P(∅)"));
  EXPECT_THAT(text.output, HasSubstr("theta "));
}

// Gripper, a domain explica has no rules for, with a model trained the pipeline's way (featurize
// and train stages) on labeled gripper plans.  The labels come from the plans' causal structure
// (an action serving a goal atom of G serves DELIVER, one serving none is ∅, the next label is the
// next action's): a stand-in, inside this test, for the domain-independent labeler of issue 22
// item 5.  The corpus: FF's plans of prob01-04 for the whole goal, the same with a useless last
// move, and FF's plans watched by someone who knows only half the goal.  FF-EXPD then plans the
// held-out prob05.
TEST(ExplainCommand, FfExpdOnGripperWithAModelTrainedOnGripperPlans) {
  test::ScratchDirectory scratch("explica-explain");
  const auto p = [&](const std::string& name) { return (scratch.path() / name).string(); };
  {
    formats::RecordFileSink<formats::LabeledPlan> sink(p("labeled.rec"), "{}");
    for (int k = 1; k <= 4; ++k) {
      formats::Problem problem;
      problem.problem_id = problem.group_id = "prob0" + std::to_string(k);
      problem.domain_name = "gripper-strips";
      std::ifstream d(gripper("domain.pddl")), q(gripper(problem.problem_id + ".pddl"));
      problem.domain_pddl.assign(std::istreambuf_iterator<char>(d), {});
      problem.problem_pddl.assign(std::istreambuf_iterator<char>(q), {});
      const planner::Task task = planner::load_task(problem.domain_pddl, "domain.pddl", problem.problem_pddl, "p.pddl");
      const planner::SearchResult ff = planner::solve_task(task, planner::PlannerConfig{});
      ASSERT_EQ(ff.status, planner::SearchStatus::solved);
      const std::vector<std::string> goal = stages::public_goal_atoms(task, {});
      std::vector<std::string> plan = planner::operator_names(task, ff.plan), detour = plan;
      detour.push_back("(move roomb rooma)");
      const std::vector<std::string> half(goal.begin(), goal.begin() + static_cast<std::ptrdiff_t>(goal.size() / 2));
      for (const auto& [id, actions, g] : {std::tuple{"ff", plan, goal}, std::tuple{"detour", detour, goal},
                                           std::tuple{"half", plan, half}}) {
        formats::LabeledPlan labeled;
        labeled.plan.plan_id = problem.problem_id + "/" + id;
        labeled.plan.problem = problem;
        labeled.plan.problem.public_goal = g;
        labeled.plan.planner = "ff";
        labeled.plan.status = "solved";
        labeled.plan.actions = actions;
        const planner::PlanValidation v = planner::validate_plan(task, actions);
        ASSERT_FALSE(v.failing_step) << v.reason;
        const stages::PlanExplanation e = stages::explain_plan(task, v.operators, g, nullptr);
        std::vector<std::vector<std::string>> current{{"START"}};
        for (const auto& a : e.actions) current.push_back(a.serves_goals.empty() ? std::vector<std::string>{}
                                                                                 : std::vector<std::string>{"DELIVER"});
        for (std::size_t i = 0; i < current.size(); ++i)
          labeled.labels.push_back({current[i], i + 1 < current.size() ? current[i + 1] : std::vector<std::string>{}});
        labeled.labeler = "test:causal";
        sink.put(labeled);
      }
    }
    sink.close();
  }
  auto r = test::run_explica("stage featurize --in plans=" + p("labeled.rec") + " -o " + p("features.rec") +
                             " -p templates=paper -p label_scheme=pair -p threads=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_explica("stage train --in sequences=" + p("features.rec") + " -o " + p("model.rec") + " -p threads=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const std::string task = gripper("domain.pddl") + " " + gripper("prob05.pddl");
  r = test::run_explica("plan " + task + " --search ff-expd --model " + p("model.rec") + " -o " + p("expd.plan"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(measures_of(r.output, "ff-expd-theta-a1").first.empty()) << r.output;
  EXPECT_FALSE(measures_of(r.output, "ff").first.empty()) << r.output;
  r = test::run_explica("validate " + task + " " + p("expd.plan"));
  EXPECT_EQ(r.exit_code, 0) << r.output;

  // The detour plan of prob01 explained with this model: the useless move is reported, for the
  // causal reason at least, and every action has the model's labels.
  write(p("detour.plan"), kGripperPlan);
  const Json e = Json::parse(test::shell_stdout(std::string(EXPLICA_BINARY) + " explain " + gripper("domain.pddl") +
                                                " " + gripper("prob01.pddl") + " " + p("detour.plan") + " --model " +
                                                p("model.rec") + " --json"));
  ASSERT_EQ(e.at("actions").size(), 12u);
  EXPECT_EQ(e.at("model").at("templates"), "action,action_args,state");
  for (const Json& a : e.at("actions")) EXPECT_TRUE(a.contains("labels")) << a.dump();
  const Json& detour = e.at("actions").at(11);
  EXPECT_TRUE(detour.at("inexplicable").get<bool>());
  EXPECT_EQ(detour.at("why").at(0), "supports no goal atom of G");
  const auto& odd = e.at("most_likely_inexplicable");
  EXPECT_NE(std::find(odd.begin(), odd.end(), Json(12)), odd.end()) << odd.dump();

  // The labeling page's explanation with this model (explica serve --model): the same builder,
  // so the same labels and θ as the command.
  const pipelines::ModelInput model = pipelines::load_model_file(p("model.rec"));
  pipelines::serve::ServiceOptions options;
  options.labels = p("labels.jsonl");
  options.tasks = {"DELIVER"};
  options.model = std::make_shared<const crf::Model>(model.model);
  options.templates = model.templates;
  options.scheme = model.scheme;
  formats::Plan served;
  served.plan_id = "prob01/detour";
  served.status = "solved";
  std::ifstream d(gripper("domain.pddl")), q(gripper("prob01.pddl"));
  served.problem.domain_pddl.assign(std::istreambuf_iterator<char>(d), {});
  served.problem.problem_pddl.assign(std::istreambuf_iterator<char>(q), {});
  std::istringstream lines(kGripperPlan);
  for (std::string line; std::getline(lines, line);) served.actions.push_back(line);
  pipelines::serve::LabelingService service({served}, options);
  service.join("ann");
  for (std::size_t step = 0; step <= 12; ++step)
    service.label("ann", served.plan_id, step, step == 0 ? std::vector<std::string>{"START"} : std::vector<std::string>{"DELIVER"}, {});
  service.finish("ann", served.plan_id);
  const Json page = Json::parse(service.explanation("ann", 0)).at("explanation");
  EXPECT_EQ(page.at("model"), e.at("model"));
  EXPECT_EQ(page.at("actions"), e.at("actions"));
}

TEST(ExplainCommand, GripperCausalLinksAndTheDetourThatSupportsNoGoal) {
  test::ScratchDirectory scratch("explica-explain");
  const auto plan = scratch.path() / "detour.plan";
  write(plan, kGripperPlan);
  const std::string task = gripper("domain.pddl") + " " + gripper("prob01.pddl");
  const auto r = test::run_explica("explain " + task + " " + plan.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json e = Json::parse(r.output);
  ASSERT_EQ(e.at("actions").size(), 12u);
  EXPECT_TRUE(e.at("model").is_null());
  // 10 (drop ball3 roomb left) needs the carry of 7 and the room of 9 and achieves its goal atom.
  const Json& drop = e.at("actions").at(9);
  EXPECT_EQ(drop.at("action"), "(drop ball3 roomb left)");
  std::map<std::string, int> from;
  for (const Json& n : drop.at("needs")) from[n.at("fact").get<std::string>()] = n.at("from").get<int>();
  EXPECT_EQ(from, (std::map<std::string, int>{{"(at-robby roomb)", 9}, {"(carry ball3 left)", 7}}));
  EXPECT_EQ(drop.at("achieves_goal"), Json({"(at ball3 roomb)"}));
  // 6 (move roomb rooma) supplies the room to the picks 7, 8 and the move 9.
  std::vector<int> to;
  for (const Json& s : e.at("actions").at(5).at("supports")) to.push_back(s.at("to").get<int>());
  std::sort(to.begin(), to.end());
  EXPECT_EQ(to, (std::vector<int>{7, 8, 9}));
  const Json& detour = e.at("actions").at(11);
  EXPECT_TRUE(detour.at("serves_no_goal").get<bool>());
  EXPECT_TRUE(detour.at("inexplicable").get<bool>());
  EXPECT_EQ(detour.at("why"), Json({"supports no goal atom of G"}));
  EXPECT_EQ(e.at("most_likely_inexplicable"), Json({12}));
  const auto text = test::run_explica("explain " + task + " " + plan.string());
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_TRUE(std::regex_search(text.output, std::regex("\\n12  \\(move roomb rooma\\) +supports no goal atom of G\\n")))
      << text.output;
}

TEST(ExplainCommand, BadInputsExitTwoNamingTheFileAndLineAndAnInvalidPlanOne) {
  test::ScratchDirectory scratch("explica-explain");
  const std::string task = gripper("domain.pddl") + " " + gripper("prob01.pddl");
  const auto p = [&](const std::string& name) { return (scratch.path() / name).string(); };
  write(p("ok.plan"), kGripperPlan);
  write(p("syntax.plan"), "(pick ball1 rooma left)\n(move rooma roomb\n");
  auto r = test::run_explica("explain " + task + " " + p("syntax.plan"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("syntax.plan:2:"));
  // Invalid (the first pick dropped): exit 1 with the step and the precondition, as validate says.
  write(p("invalid.plan"), std::string(kGripperPlan).substr(std::string(kGripperPlan).find('\n') + 1));
  r = test::run_explica("explain " + task + " " + p("invalid.plan"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("invalid: step 3 (drop ball1 roomb left)"));
  EXPECT_THAT(r.output, HasSubstr("does not hold"));
  EXPECT_EQ(test::run_explica("validate " + task + " " + p("invalid.plan")).exit_code, 1);
  write(p("broken.pddl"), "(define (problem x) (:domain gripper-strips)\n (:objects a) (:init (free a b)) (:goal (free a)))");
  r = test::run_explica("explain " + gripper("domain.pddl") + " " + p("broken.pddl") + " " + p("ok.plan"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("broken.pddl:2:"));
  r = test::run_explica("explain " + task + " " + p("ok.plan") + " --public-goal '(at ball9 roomb)'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--public-goal: public goal atom (at ball9 roomb) is not a fluent atom of the problem's goal"));
  write(p("model.rec"), "not a model\n");
  r = test::run_explica("explain " + task + " " + p("ok.plan") + " --model " + p("model.rec"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("model.rec"));
  r = test::run_explica("plan " + task + " --search ff-expd");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--search ff-expd needs --model"));
  r = test::run_explica("plan " + task + " --model " + p("model.rec"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = test::run_explica("plan " + task + " --search ff-expd --model " + p("model.rec") + " --alpha -1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--alpha"));
  EXPECT_EQ(test::run_explica("explain --help").exit_code, 0);
}

}  // namespace
}  // namespace explica
