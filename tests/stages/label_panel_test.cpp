// Simulated annotator panels (stages/label_panel.hpp): the exact labeler survives as a panel of
// one faithful annotator; each deviation changes labels the way its rule says; labels depend on
// the plan's identity, not its place in the stream; the ground truth is the panel mean; Fleiss' κ.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "formats/memory_stream.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_solver.hpp"
#include "stages/label.hpp"
#include "stages/label_encoding.hpp"
#include "stages/label_panel.hpp"
#include "stages/measures/panel_truth.hpp"
#include "tests/stages/rover_corpus.hpp"
#include "tests/stages/blocks_plan.hpp"

namespace explica::stages {
namespace {

std::vector<formats::Plan> rover_plans(int count, std::uint64_t seed = 14) {
  std::vector<formats::Plan> plans;
  for (auto& lp : test::rover_corpus(count, seed, 6)) plans.push_back(std::move(lp.plan));
  return plans;
}

std::vector<formats::LabeledPlan> run(std::vector<formats::Plan> plans, const LabelParameters& parameters,
                                      LabelSummary* summary = nullptr) {
  formats::VectorSource<formats::Plan> source(std::move(plans));
  formats::VectorSink<formats::LabeledPlan> sink;
  const auto s = label(source, sink, parameters);
  if (summary) *summary = s;
  return sink.records;
}

LabelParameters panel(const std::string& noise, const std::string& distance = "grid", const std::string& next = "optimal",
                      const std::string& ties = "none", const std::string& sequences = "each", unsigned annotators = 1,
                      const std::string& lapses = "0") {
  LabelParameters p;
  p.labeler = "panel";
  p.threads = 1;
  p.panel = parse_panel_parameters(annotators, 7, noise, lapses, distance, next, ties, sequences);
  return p;
}

bool same(const std::vector<formats::StepLabel>& a, const std::vector<formats::StepLabel>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].current != b[i].current || a[i].next != b[i].next) return false;
  return true;
}

bool same(const std::vector<std::vector<formats::StepLabel>>& a, const std::vector<std::vector<formats::StepLabel>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!same(a[k], b[k])) return false;
  return true;
}

// How many (current, next) labels differ between two labelings of the same plans.
std::size_t differences(const std::vector<formats::LabeledPlan>& a, const std::vector<formats::LabeledPlan>& b) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    for (std::size_t i = 0; i < a[k].labels.size(); ++i)
      n += a[k].labels[i].current != b[k].labels[i].current || a[k].labels[i].next != b[k].labels[i].next;
  return n;
}

TEST(LabelPanel, OneFaithfulAnnotatorIsTheExactLabeler) {
  const auto plans = rover_plans(12);
  LabelParameters oracle;
  oracle.threads = 1;
  const auto exact = run(plans, oracle);
  const auto faithful = run(plans, panel("0"));
  ASSERT_EQ(exact.size(), faithful.size());
  EXPECT_EQ(differences(exact, faithful), 0u);
  EXPECT_EQ(faithful[0].labeler, "panel:1");
}

TEST(LabelPanel, EachDeviationChangesSomeLabelsAndOnlyItsOwn) {
  const auto plans = rover_plans(40);
  const auto exact = run(plans, panel("0"));
  const auto straight = run(plans, panel("0", "straight"));
  const auto greedy = run(plans, panel("0", "grid", "greedy"));
  const auto ties = run(plans, panel("0", "grid", "optimal", "OBSERVE>COLLECT>STORE"));
  EXPECT_GT(differences(exact, straight), 0u);
  EXPECT_GT(differences(exact, greedy), 0u);
  EXPECT_GT(differences(exact, ties), 0u);
  std::size_t empty_exact = 0, empty_ties = 0;
  for (std::size_t k = 0; k < exact.size(); ++k)
    for (std::size_t i = 0; i < exact[k].labels.size(); ++i) {
      // The greedy guess changes next labels only; a current label is the same task.
      EXPECT_EQ(exact[k].labels[i].current, greedy[k].labels[i].current);
      // A tie preference only fills in what would have been ∅.
      if (!exact[k].labels[i].current.empty()) {
        EXPECT_EQ(exact[k].labels[i].current, ties[k].labels[i].current);
      }
      empty_exact += exact[k].labels[i].current.empty() + exact[k].labels[i].next.empty();
      empty_ties += ties[k].labels[i].current.empty() + ties[k].labels[i].next.empty();
    }
  EXPECT_LT(empty_ties, empty_exact);
}

TEST(LabelPanel, NoiseReplacesLabelsAtAboutItsRateWithTasksOrEmpty) {
  const auto plans = rover_plans(40);
  const auto exact = run(plans, panel("0"));
  const auto noisy = run(plans, panel("0.3"));
  std::size_t changed = 0, labels = 0;
  for (std::size_t k = 0; k < exact.size(); ++k) {
    EXPECT_EQ(noisy[k].labels[0].current, std::vector<std::string>{"START"});
    for (std::size_t i = 1; i < exact[k].labels.size(); ++i) {
      ++labels;
      changed += exact[k].labels[i].current != noisy[k].labels[i].current;
      for (const auto& task : noisy[k].labels[i].current)
        EXPECT_TRUE(task == "COLLECT" || task == "STORE" || task == "OBSERVE") << task;
    }
  }
  // A replaced label is a uniform draw from 4 values, so it changes with probability about 0.3 × 3/4.
  const double rate = double(changed) / double(labels);
  EXPECT_GT(rate, 0.15) << rate;
  EXPECT_LT(rate, 0.30) << rate;
}

TEST(LabelPanel, LapsesRepeatThePreviousLabel) {
  const auto plans = rover_plans(20);
  const auto lapsing = run(plans, panel("0", "grid", "optimal", "none", "each", 1, "1"));
  for (const auto& lp : lapsing)
    for (std::size_t i = 2; i < lp.labels.size(); ++i) {
      EXPECT_EQ(lp.labels[i].current, lp.labels[1].current);
      EXPECT_EQ(lp.labels[i].next, lp.labels[1].next);
    }
}

TEST(LabelPanel, LabelsDependOnThePlanNotItsPositionOrTheThreads) {
  auto plans = rover_plans(10);
  auto p = panel("0.2", "grid,straight", "optimal,greedy", "none", "each", 3);
  const auto forward = run(plans, p);
  std::reverse(plans.begin(), plans.end());
  p.threads = 3;
  const auto backward = run(plans, p);
  ASSERT_EQ(forward.size(), 30u);
  for (std::size_t k = 0; k < 10; ++k)
    for (std::size_t a = 0; a < 3; ++a) {
      const auto& f = forward[3 * k + a];
      const auto& b = backward[3 * (9 - k) + a];
      EXPECT_EQ(f.plan.plan_id, b.plan.plan_id);
      EXPECT_EQ(f.labeler, b.labeler);
      for (std::size_t i = 0; i < f.labels.size(); ++i) {
        EXPECT_EQ(f.labels[i].current, b.labels[i].current);
        EXPECT_EQ(f.labels[i].next, b.labels[i].next);
      }
    }
  // Another seed is another panel.
  auto other = panel("0.2", "grid,straight", "optimal,greedy", "none", "each", 3);
  other.panel.seed = 8;
  EXPECT_GT(differences(forward, run(rover_plans(10), other)), 0u);
}

TEST(LabelPanel, MajorityWritesOneRecordWithEveryAnnotatorAndTheirAgreement) {
  const auto plans = rover_plans(8);
  LabelSummary summary;
  const auto out = run(plans, panel("0.1", "grid,grid,straight", "optimal", "none", "majority", 3), &summary);
  ASSERT_EQ(out.size(), 8u);
  EXPECT_EQ(summary.records, 8u);
  EXPECT_EQ(summary.agreement.plans, 8u);
  const double kappa = summary.agreement.pair.kappa();
  EXPECT_GT(kappa, 0.3);
  EXPECT_LT(kappa, 1.0);
  for (const auto& lp : out) {
    EXPECT_EQ(lp.labeler, "panel");
    const auto sequences = measures::panel_labels_of(lp.plan.problem);
    ASSERT_EQ(sequences.size(), 3u);
    EXPECT_TRUE(same(lp.labels, majority_labels(sequences)));
    // The ground truth is the mean over the panel, not the measure of the majority vote.
    const double mean = (measures::explicability(sequences[0]) + measures::explicability(sequences[1]) +
                         measures::explicability(sequences[2])) / 3;
    EXPECT_DOUBLE_EQ(measures::panel_mean(measures::EquationSixExplicability(), sequences), mean);
  }
}

TEST(LabelPanel, MajorityVoteWithoutPluralityIsEmpty) {
  using L = formats::StepLabel;
  const std::vector<std::vector<L>> panel = {
      {{{"START"}, {"COLLECT"}}, {{"COLLECT"}, {"STORE"}}, {{"STORE"}, {}}},
      {{{"START"}, {"COLLECT"}}, {{"COLLECT"}, {"OBSERVE"}}, {{"OBSERVE"}, {}}},
      {{{"START"}, {"STORE"}}, {{}, {}}, {{"COLLECT"}, {}}}};
  const auto m = majority_labels(panel);
  EXPECT_EQ(m[0].current, std::vector<std::string>{"START"});
  EXPECT_EQ(m[0].next, std::vector<std::string>{"COLLECT"});
  EXPECT_EQ(m[1].current, std::vector<std::string>{"COLLECT"});
  EXPECT_TRUE(m[1].next.empty()) << "STORE, OBSERVE, ∅: no plurality";
  EXPECT_TRUE(m[2].current.empty()) << "STORE, OBSERVE, COLLECT: no plurality";
}

TEST(LabelPanel, FleissKappaOnKnownRatings) {
  measures::FleissKappa perfect;
  perfect.add({"A", "A", "A"});
  perfect.add({"B", "B", "B"});
  EXPECT_DOUBLE_EQ(perfect.kappa(), 1.0);
  EXPECT_DOUBLE_EQ(perfect.disagreement(), 0.0);
  measures::FleissKappa chance;  // agreement on half the subjects, categories 50/50: κ = 0
  chance.add({"A", "A"});
  chance.add({"B", "B"});
  chance.add({"A", "B"});
  chance.add({"B", "A"});
  EXPECT_NEAR(chance.kappa(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(chance.disagreement(), 0.5);
  measures::FleissKappa one_category;
  one_category.add({"A", "A"});
  EXPECT_TRUE(std::isnan(one_category.kappa()));
  // Fleiss (1971), the worked example of Wikipedia's article: 10 subjects, 14 raters, κ = 0.210.
  const std::vector<std::vector<int>> table = {{0, 0, 0, 0, 14}, {0, 2, 6, 4, 2}, {0, 0, 3, 5, 6}, {0, 3, 9, 2, 0},
                                               {2, 2, 8, 1, 1},  {7, 7, 0, 0, 0}, {3, 2, 6, 3, 0}, {2, 5, 3, 2, 2},
                                               {6, 5, 2, 1, 0},  {0, 2, 2, 3, 7}};
  measures::FleissKappa fleiss;
  for (const auto& row : table) {
    std::vector<std::string> ratings;
    for (std::size_t j = 0; j < row.size(); ++j) ratings.insert(ratings.end(), row[j], std::string(1, char('1' + j)));
    fleiss.add(ratings);
  }
  EXPECT_NEAR(fleiss.kappa(), 0.210, 0.0005);
}

TEST(LabelPanel, PanelLabelsRoundTripThroughTheAttribute) {
  using L = formats::StepLabel;
  const std::vector<std::vector<L>> panel = {{{{"START"}, {"COLLECT"}}, {{}, {}}, {{"COLLECT", "OBSERVE"}, {}}},
                                             {{{"START"}, {}}, {{"STORE"}, {"OBSERVE"}}, {{}, {"STORE"}}}};
  EXPECT_TRUE(same(measures::decode_panel_labels(measures::encode_panel_labels(panel)), panel));
}

TEST(LabelPanel, BadParametersNameTheParameterAndTheValue) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { parse_panel_parameters(3, 1, "1.5", "0", "grid", "optimal", "none", "each"); }).find("noise = '1.5'"),
            std::string::npos);
  EXPECT_NE(message([] { parse_panel_parameters(2, 1, "0.1,0.1,0.1", "0", "grid", "optimal", "none", "each"); })
                .find("3 values for 2 annotators"),
            std::string::npos);
  EXPECT_NE(message([] { parse_panel_parameters(1, 1, "0", "0", "manhattan", "optimal", "none", "each"); }).find("distance"),
            std::string::npos);
  EXPECT_NE(message([] { parse_panel_parameters(1, 1, "0", "0", "grid", "optimal", "OBSERVE>FLY", "each"); }).find("tie_break"),
            std::string::npos);
  EXPECT_NE(message([] { parse_panel_parameters(1, 1, "0", "0", "grid", "optimal", "none", "some"); }).find("sequences"),
            std::string::npos);
  // A shorter list repeats: grid, straight, grid.
  const auto p = parse_panel_parameters(3, 1, "0", "0", "grid,straight", "optimal", "none", "each");
  EXPECT_EQ(p.annotators[2].judgement.distance, rover::RoverDistance::grid);
  EXPECT_EQ(p.annotators[1].judgement.distance, rover::RoverDistance::straight_line);
}

TEST(LabelPanel, BlocksPlansTakeNoiseButNoRoverJudgement) {
  const formats::Plan plan = test::solved_blocks_plan();
  const auto out = run({plan}, panel("1", "grid", "optimal", "none", "majority", 3));
  ASSERT_EQ(out.size(), 1u);
  for (const auto& step : out[0].labels) EXPECT_TRUE(step.next.empty());
  EXPECT_THROW(run({plan}, panel("0", "straight")), std::invalid_argument);
}

// The log names the settings of the rules that judged the plans: rover settings for rover plans,
// "the blocks rule" for blocks plans, never rover's grid distance for a panel that judged none.
TEST(LabelPanel, TheDescriptionNamesOnlyTheRulesThatJudgedPlans) {
  LabelSummary summary;
  run(rover_plans(3), panel("0.1", "straight", "greedy"), &summary);
  EXPECT_EQ(summary.judged.rover, 3u);
  EXPECT_EQ(summary.judged.blocks + summary.judged.causal, 0u);
  const auto rover_lines = describe_panel(panel("0.1", "straight", "greedy").panel, summary.judged);
  ASSERT_EQ(rover_lines.size(), 1u);
  EXPECT_EQ(rover_lines[0], "1: noise 0.10, lapses 0.00, straight-line distance, greedy next, ties ∅");

  const formats::Plan plan = test::solved_blocks_plan();
  run({plan}, panel("0.1"), &summary);
  EXPECT_EQ(summary.judged.blocks, 1u);
  EXPECT_EQ(summary.judged.rover, 0u);
  const auto blocks_lines = describe_panel(panel("0.1").panel, summary.judged);
  EXPECT_EQ(blocks_lines.at(0), "1: noise 0.10, lapses 0.00, the blocks rule");
  EXPECT_EQ(blocks_lines.at(0).find("distance"), std::string::npos);

  PanelJudgementCounts mixed;
  mixed.rover = 2;
  mixed.causal = 5;
  EXPECT_EQ(describe_panel(panel("0").panel, mixed).at(0),
            "1: noise 0.00, lapses 0.00, grid distance, optimal next, ties ∅ (2 plans); causal links (5 plans)");
}

}  // namespace
}  // namespace explica::stages
