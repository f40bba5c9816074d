// The label stage: labelers by name, imported human labels matched by plan_id, skipped plans.
#include <gtest/gtest.h>

#include "formats/memory_stream.hpp"

#include <algorithm>
#include <fstream>
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_solver.hpp"
#include "stages/label.hpp"
#include "stages/rover/rover_generator.hpp"
#include "stages/rover/rover_solver.hpp"
#include "tests/stages/blocks_plan.hpp"

namespace explica::stages {
namespace {

formats::Plan rover_plan(std::uint64_t index) {
  const rover::RoverProblemGenerator generator({}, 4);
  formats::Plan plan;
  plan.problem = generator.problem(index);
  plan.plan_id = plan.problem.problem_id + "/optimal";
  plan.status = "solved";
  plan.actions = *rover::optimal_plan(rover::layout_of(plan.problem), rover::RoverGoal::full_goal);
  return plan;
}

std::vector<formats::LabeledPlan> run(std::vector<formats::Plan> plans, const LabelParameters& parameters,
                                      LabelSummary* summary = nullptr) {
  formats::VectorSource<formats::Plan> source(std::move(plans));
  formats::VectorSink<formats::LabeledPlan> sink;
  const auto s = label(source, sink, parameters);
  if (summary) *summary = s;
  EXPECT_TRUE(sink.closed);
  return sink.records;
}

TEST(LabelStage, RoverOracleLabelsEveryStepAndSkipsUnsolvedPlans) {
  auto unsolved = rover_plan(2);
  unsolved.status = "unsolvable";
  unsolved.actions.clear();
  LabelSummary summary;
  const auto out = run({rover_plan(0), unsolved, rover_plan(1)}, {}, &summary);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(summary.labeled, 2u);
  EXPECT_EQ(summary.skipped_unsolved, 1u);
  for (const auto& lp : out) {
    EXPECT_EQ(lp.labeler, "rover-oracle");
    EXPECT_EQ(lp.labels.size(), lp.plan.actions.size() + 1);
    EXPECT_EQ(lp.labels[0].current, std::vector<std::string>{"START"});
  }
}

TEST(LabelStage, InapplicableActionIsAnErrorNamingThePlan) {
  auto plan = rover_plan(0);
  plan.actions.insert(plan.actions.begin(), "(load l0)");
  try {
    run({plan}, {});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(plan.plan_id), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("step 1"), std::string::npos) << e.what();
  }
}

TEST(LabelStage, BlocksSimulatedHuman) {
  const formats::Plan plan = test::solved_blocks_plan();
  LabelParameters parameters;
  parameters.labeler = "blocks-uniform-cost";
  const auto out = run({plan}, parameters);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].labeler, "blocks-uniform-cost");
  EXPECT_EQ(out[0].labels.back().current, std::vector<std::string>{"BUILD-TOWER"});
}

TEST(LabelStage, ImportedLabelsMatchedByPlanId) {
  const auto a = rover_plan(0), b = rover_plan(1);
  LabelParameters parameters;
  parameters.labeler = "import:annotator-7.jsonl";
  std::vector<formats::StepLabel> labels(a.actions.size() + 1, formats::StepLabel{{"C"}, {}});
  parameters.imported[a.plan_id] = labels;
  parameters.skip_plans_without_imported_labels = true;
  EXPECT_THROW(run({a, b}, parameters), std::invalid_argument) << "C is not a rover task";
  parameters.skip_plans_without_imported_labels = false;
  for (auto& l : labels) l.current = {"COLLECT"};
  parameters.imported[a.plan_id] = labels;
  EXPECT_THROW(run({a, b}, parameters), std::invalid_argument) << "plan b has no labels";
  parameters.skip_plans_without_imported_labels = true;
  LabelSummary summary;
  const auto out = run({a, b}, parameters, &summary);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].labeler, "human:annotator-7.jsonl");
  EXPECT_EQ(out[0].labels.size(), labels.size());
  EXPECT_EQ(summary.skipped_without_labels, 1u);
  parameters.imported[a.plan_id].pop_back();
  EXPECT_THROW(run({a}, parameters), std::invalid_argument) << "label count must be actions + 1";
}

TEST(LabelStage, UnknownLabelerIsRejected) {
  LabelParameters parameters;
  parameters.labeler = "oracle";
  EXPECT_THROW(make_plan_labeler(parameters), std::invalid_argument);
}

}  // namespace
}  // namespace explica::stages

// The commands end to end: label, export to CSV, import back, measure both.
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "formats/record_file_stream.hpp"
#include "tests/pipelines/command_runner.hpp"

namespace explica::stages {
namespace {

TEST(LabelCommands, LabelExportImportMeasureRoundTrip) {
  const auto dir = std::filesystem::temp_directory_path() / ("explica_label_cmd_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    formats::RecordFileSink<formats::Plan> sink(dir / "plans.rec", "{}");
    for (std::uint64_t k = 0; k < 5; ++k) sink.put(rover_plan(k));
    sink.close();
  }
  const std::string e = std::string(EXPLICA_BINARY) + " ";
  const std::string d = dir.string() + "/";
  ASSERT_EQ(std::system((e + "label " + d + "plans.rec -o " + d + "labeled.rec 2>/dev/null").c_str()), 0);
  ASSERT_EQ(std::system((e + "labels export " + d + "labeled.rec -o " + d + "labels.csv").c_str()), 0);
  ASSERT_EQ(std::system((e + "labels import " + d + "plans.rec " + d + "labels.csv -o " + d + "imported.rec 2>/dev/null").c_str()), 0);
  const std::string direct = test::shell_stdout(e + "measure " + d + "labeled.rec");
  EXPECT_EQ(std::count(direct.begin(), direct.end(), '\n'), 5);
  EXPECT_EQ(test::shell_stdout(e + "measure " + d + "imported.rec"), direct);
  EXPECT_EQ(test::shell_stdout(e + "measure " + d + "labels.csv"), direct);
  // A label file that does not fit the plans is bad input (exit 2).
  ASSERT_EQ(std::system((e + "labels export " + d + "labeled.rec -o " + d + "labels.jsonl").c_str()), 0);
  std::string text = test::shell_stdout("head -n 2 " + d + "labels.jsonl");
  { std::ofstream(dir / "short.jsonl") << text; }
  const int status = std::system((e + "labels import " + d + "plans.rec " + d + "short.jsonl -o " + d + "x.rec 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace explica::stages
