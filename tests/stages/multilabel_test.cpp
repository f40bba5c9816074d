// Multi-label actions (the paper's L = 2^T) end to end in the stages: the rover-multilabel
// labeler, the CRF label encoding of sets, and θ/β of set labels (Eq. 6 counts a set once,
// eq7-sets lets a set serve each of its tasks and equals Eq. 7 on single-task labels).
#include <gtest/gtest.h>

#include "formats/memory_stream.hpp"
#include "stages/label.hpp"
#include "stages/label_encoding.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/rover/rover_generator.hpp"
#include "stages/rover/rover_multilabel.hpp"
#include "tests/stages/rover_corpus.hpp"

namespace explica::stages {
namespace {

using formats::StepLabel;

TEST(MultiLabelRover, AgreesWithTheOracleWhereItsLabelsHoldOneTaskAndSetsOnlyWhereTheOracleSaysEmpty) {
  const auto corpus = test::rover_corpus(80, 17, 6);  // the oracle's labels
  rover::RoverProblemGenerator generator([] {
    rover::RoverGeneratorParameters p;
    p.max_hidden = 6;
    return p;
  }(), 17);
  rover::RoverDistanceCache cache;
  std::size_t set_currents = 0, set_nexts = 0, actions = 0;
  for (std::size_t k = 0; k < corpus.size(); ++k) {
    const auto& oracle = corpus[k].labels;
    const auto sets = rover::label_rover_plan_with_sets(generator.layout(k), corpus[k].plan.actions, cache);
    ASSERT_EQ(sets.size(), oracle.size());
    EXPECT_EQ(sets[0].current, oracle[0].current);
    for (std::size_t i = 0; i < sets.size(); ++i) {
      const std::string where = corpus[k].plan.plan_id + " a" + std::to_string(i);
      if (i > 0) ++actions;
      if (sets[i].current.size() >= 2) {
        ++set_currents;
        EXPECT_TRUE(oracle[i].current.empty() && oracle[i].next.empty()) << where << ": a set where the oracle has a task";
        continue;
      }
      EXPECT_EQ(sets[i].current, oracle[i].current) << where;
      if (sets[i].next.size() >= 2) {
        ++set_nexts;
        EXPECT_TRUE(oracle[i].next.empty()) << where;
      } else {
        EXPECT_EQ(sets[i].next, oracle[i].next) << where;
      }
    }
  }
  // One move serving two targets is common on a 4x4 grid: the variant has something to learn.
  EXPECT_GT(set_currents, actions / 100) << set_currents << " set labels in " << actions << " actions";
  EXPECT_GT(set_nexts, 0u);
}

TEST(MultiLabelRover, IsALabelerOfTheLabelStageAndSortsItsSets) {
  const auto corpus = test::rover_corpus(30, 23, 6);
  std::vector<formats::Plan> plans;
  for (const auto& lp : corpus) plans.push_back(lp.plan);
  formats::VectorSource<formats::Plan> in(plans);
  formats::VectorSink<formats::LabeledPlan> out;
  LabelParameters p;
  p.labeler = "rover-multilabel";
  p.threads = 2;
  label(in, out, p);
  ASSERT_EQ(out.records.size(), plans.size());
  bool saw_set = false;
  for (const auto& lp : out.records) {
    EXPECT_EQ(lp.labeler, "rover-multilabel");
    for (const auto& step : lp.labels) {
      EXPECT_TRUE(std::is_sorted(step.current.begin(), step.current.end()));
      EXPECT_TRUE(std::is_sorted(step.next.begin(), step.next.end()));
      saw_set = saw_set || step.current.size() > 1;
    }
  }
  EXPECT_TRUE(saw_set);
}

TEST(SetLabelEncoding, ASetIsOneSortedCrfLabelAndSingleLabelsEncodeAsBefore) {
  EXPECT_EQ(encode_step_label({{"OBSERVE", "COLLECT"}, {"STORE"}}, LabelScheme::Pair), "COLLECT+OBSERVE>STORE");
  EXPECT_EQ(encode_step_label({{"COLLECT", "OBSERVE"}, {"STORE"}}, LabelScheme::Pair), "COLLECT+OBSERVE>STORE");
  EXPECT_EQ(encode_step_label({{"COLLECT", "OBSERVE"}, {"STORE", "COLLECT"}}, LabelScheme::Current), "COLLECT+OBSERVE");
  const StepLabel back = decode_step_label("COLLECT+OBSERVE>COLLECT+STORE", LabelScheme::Pair);
  EXPECT_EQ(back.current, (std::vector<std::string>{"COLLECT", "OBSERVE"}));
  EXPECT_EQ(back.next, (std::vector<std::string>{"COLLECT", "STORE"}));
  // Single-task and empty labels: the strings every existing model and record file holds.
  EXPECT_EQ(encode_step_label({{"START"}, {"C"}}, LabelScheme::Pair), "START>C");
  EXPECT_EQ(encode_step_label({{"C"}, {"S"}}, LabelScheme::Pair), "C>S");
  EXPECT_EQ(encode_step_label({{}, {}}, LabelScheme::Pair), "->-");
  EXPECT_EQ(encode_step_label({{"C"}, {}}, LabelScheme::Current), "C");
}

// a_0 (START, {C}), a_1 ({C, O}, {C}), a_2 ({C}, {S}), a_3 ({S}, ∅), a_4 (∅, ∅).
std::vector<StepLabel> worked_example() {
  return {{{"START"}, {"C"}}, {{"C", "O"}, {"C"}}, {{"C"}, {"S"}}, {{"S"}, {}}, {{}, {}}};
}

TEST(SetLabelMeasures, ExplicabilityCountsASetLabelOnce) {
  EXPECT_DOUBLE_EQ(measures::explicability(worked_example()), 3.0 / 4.0);
}

TEST(SetLabelMeasures, ASetServesEachOfItsTasks) {
  const auto eq7 = measures::make_predictability_measure("eq7");
  const auto sets = measures::make_predictability_measure("eq7-sets");
  // Eq. 7 literally: a_0 predicted {C} but a_1 is {C, O} (no match); a_1 has two tasks (never
  // counted); a_2 and a_3 count: 2 of 5.
  EXPECT_DOUBLE_EQ((*eq7)(worked_example()), 2.0 / 5.0);
  // eq7-sets: a_0's C is one of a_1's tasks; a_1 counts and its next C is a_2's; a_2, a_3 as
  // before; a_4 is ∅: 4 of 5.
  EXPECT_DOUBLE_EQ((*sets)(worked_example()), 4.0 / 5.0);
  EXPECT_EQ(sets->name(), "eq7-sets");
  EXPECT_EQ(measures::predictability_measure_names(), (std::vector<std::string>{"eq7", "eq7-sets"}));
}

TEST(SetLabelMeasures, EqualsEquationSevenOnSingleTaskLabels) {
  const auto eq7 = measures::make_predictability_measure("eq7");
  const auto sets = measures::make_predictability_measure("eq7-sets");
  for (const auto& lp : test::rover_corpus(40, 29, 6)) EXPECT_DOUBLE_EQ((*sets)(lp.labels), (*eq7)(lp.labels)) << lp.plan.plan_id;
  EXPECT_DOUBLE_EQ((*sets)({{{"START"}, {}}}), 1.0);  // N = 0
}

}  // namespace
}  // namespace explica::stages
