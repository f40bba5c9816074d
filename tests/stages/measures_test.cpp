// θ (Eq. 6) and β (Eq. 7): hand-computed sequences, and agreement with a re-implementation
// written straight from the formulas on thousands of random sequences.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>
#include <random>
#include <set>

#include "formats/label_files.hpp"
#include "stages/measures/label_measures.hpp"
#include "tests/pipelines/command_runner.hpp"

namespace explica::stages::measures {
namespace {

using formats::StepLabel;
using Labels = std::vector<StepLabel>;

StepLabel step(std::vector<std::string> current, std::vector<std::string> next) { return {std::move(current), std::move(next)}; }

// The first five steps of the paper's Fig. 2: (START,C) (C,S) (C,S) (O,S) (∅,∅).
Labels figure_two_prefix() {
  return {step({"START"}, {"C"}), step({"C"}, {"S"}), step({"C"}, {"S"}), step({"O"}, {"S"}), step({}, {})};
}

TEST(Explicability, CountsActionsWithALabelOverN) {
  EXPECT_DOUBLE_EQ(explicability(figure_two_prefix()), 3.0 / 4.0);
}

TEST(Explicability, IgnoresTheStartEntry) {
  Labels labels = {step({}, {}), step({"C"}, {})};
  EXPECT_DOUBLE_EQ(explicability(labels), 1.0);
}

TEST(Explicability, MultiLabelActionCountsOnce) {
  Labels labels = {step({"START"}, {}), step({"C", "O"}, {}), step({}, {})};
  EXPECT_DOUBLE_EQ(explicability(labels), 0.5);
}

TEST(Measures, EmptyPlanIsFullyExplicableAndPredictable) {
  EXPECT_DOUBLE_EQ(explicability({step({"START"}, {})}), 1.0);
  EXPECT_DOUBLE_EQ(predictability({step({"START"}, {})}), 1.0);
  EXPECT_DOUBLE_EQ(explicability({}), 1.0);
  EXPECT_DOUBLE_EQ(predictability({}), 1.0);
}

TEST(Predictability, FigureTwoPrefixByHand) {
  // i=0: START, next C = L(a_1) = C -> counts.
  // i=1: C, first different current label is a_3 = O, next S ≠ O -> no.
  // i=2: same -> no.
  // i=3: O, a_4 = ∅, next S ≠ ∅; later next labels not all ∅ -> no.
  // i=4: |∅| ≠ 1 -> no.
  EXPECT_DOUBLE_EQ(predictability(figure_two_prefix()), 1.0 / 5.0);
}

TEST(Predictability, CorrectPredictionsOfTheNextTaskCount) {
  Labels labels = {step({"START"}, {"C"}), step({"C"}, {"S"}), step({"C"}, {"S"}), step({"S"}, {"O"}),
                   step({"O"}, {}), step({"O"}, {})};
  // i=0..3 predict the next task correctly; i=4,5: all later next labels are ∅.
  EXPECT_DOUBLE_EQ(predictability(labels), 1.0);
}

TEST(Predictability, LastTaskWithNonEmptyNextLabelDoesNotCount) {
  Labels labels = {step({"START"}, {"C"}), step({"C"}, {"S"})};
  // i=1: no later action, a_j = a_N itself: S ≠ C, and L²(a_1) ≠ ∅.
  EXPECT_DOUBLE_EQ(predictability(labels), 0.5);
}

TEST(Predictability, EmptyNextLabelEqualsAnInexplicableFollower) {
  // Taken literally, L²(a_1) = ∅ = L(a_2) counts, even though a_3 has a next label.
  Labels labels = {step({"START"}, {"C"}), step({"C"}, {}), step({}, {}), step({"C"}, {"S"})};
  EXPECT_DOUBLE_EQ(predictability(labels), 2.0 / 4.0);
}

TEST(Predictability, MultiLabelCurrentNeverCounts) {
  Labels labels = {step({"START"}, {"C", "O"}), step({"C", "O"}, {})};
  // i=0: next {C,O} = L(a_1) -> counts; i=1: |L| = 2 -> no.
  EXPECT_DOUBLE_EQ(predictability(labels), 0.5);
}

TEST(Predictability, LabelsCompareAsSets) {
  Labels labels = {step({"START"}, {"O", "C", "C"}), step({"C", "O"}, {}), step({"X"}, {})};
  EXPECT_DOUBLE_EQ(predictability(labels), 2.0 / 3.0);
}

TEST(Predictability, StartIsAlwaysTheLabelOfTheFirstEntry) {
  Labels stored_start = {step({"START"}, {"C"}), step({"C"}, {})};
  Labels no_start = {step({}, {"C"}), step({"C"}, {})};
  EXPECT_DOUBLE_EQ(predictability(stored_start), predictability(no_start));
  EXPECT_DOUBLE_EQ(predictability(no_start), 1.0);
}

TEST(MeasureRegistry, DefaultsByNameAndUnknownNamesRejected) {
  EXPECT_EQ(make_explicability_measure("eq6")->name(), "eq6");
  EXPECT_EQ(make_predictability_measure("default")->name(), "eq7");
  EXPECT_THROW(make_explicability_measure("eq9"), std::invalid_argument);
  EXPECT_THROW(make_predictability_measure(""), std::invalid_argument);
}

// ---- the independent re-implementation: quantifiers as loops over std::set labels ----

using Set = std::set<std::string>;

Set current_of(const Labels& labels, std::size_t i) {
  if (i == 0) return {"START"};
  return Set(labels[i].current.begin(), labels[i].current.end());
}
Set next_of(const Labels& labels, std::size_t i) { return Set(labels[i].next.begin(), labels[i].next.end()); }

double brute_theta(const Labels& labels) {
  const std::size_t n = labels.size() - 1;
  if (n == 0) return 1.0;
  int sum = 0;
  for (std::size_t i = 1; i <= n; ++i) sum += current_of(labels, i).empty() ? 0 : 1;
  return double(sum) / double(n);
}

double brute_beta(const Labels& labels) {
  const std::size_t n = labels.size() - 1;
  if (n == 0) return 1.0;
  int sum = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    if (current_of(labels, i).size() != 1) continue;
    std::size_t j = n;  // "or the last action in the plan if no such action"
    for (std::size_t k = i + 1; k <= n; ++k) {
      if (current_of(labels, k) != current_of(labels, i)) {
        j = k;
        break;
      }
    }
    bool all_next_empty = true;
    for (std::size_t k = i; k <= n; ++k) all_next_empty = all_next_empty && next_of(labels, k).empty();
    if (next_of(labels, i) == current_of(labels, j) || all_next_empty) ++sum;
  }
  return double(sum) / double(n + 1);
}

std::vector<std::string> random_label(std::mt19937_64& rng, bool multi) {
  static const char* tasks[] = {"C", "S", "O"};
  std::vector<std::string> label;
  const unsigned draw = unsigned(rng() % 8);
  if (draw < 2) return label;  // ∅, often enough to make runs of empty next labels
  label.push_back(tasks[rng() % 3]);
  if (multi && rng() % 4 == 0) label.push_back(tasks[rng() % 3]);
  return label;
}

TEST(MeasuresAgainstBruteForce, RandomSingleAndMultiLabelSequences) {
  std::mt19937_64 rng(20170529);
  EquationSixExplicability theta;
  EquationSevenPredictability beta;
  for (int trial = 0; trial < 5000; ++trial) {
    const bool multi = trial % 2 == 1;
    const std::size_t n = rng() % 12;
    Labels labels(n + 1);
    labels[0].current = {"START"};
    labels[0].next = random_label(rng, multi);
    for (std::size_t i = 1; i <= n; ++i) {
      labels[i].current = random_label(rng, multi);
      labels[i].next = random_label(rng, multi);
      // Long runs of an equal current label exercise the search for a_j.
      if (i > 1 && rng() % 3 == 0) labels[i].current = labels[i - 1].current;
    }
    ASSERT_DOUBLE_EQ(theta(labels), brute_theta(labels)) << "trial " << trial;
    ASSERT_DOUBLE_EQ(beta(labels), brute_beta(labels)) << "trial " << trial;
  }
}

}  // namespace
}  // namespace explica::stages::measures

// `explica measure` end to end: random label files, both formats, against the brute force.
namespace explica::stages::measures {
namespace {

TEST(MeasureCommand, AgreesWithTheBruteForceOnRandomLabelFiles) {
  std::mt19937_64 rng(6);
  std::vector<formats::PlanLabels> plans;
  for (int p = 0; p < 300; ++p) {
    formats::PlanLabels plan{"plan-" + std::to_string(p), {}};
    const std::size_t n = rng() % 15;
    plan.labels.resize(n + 1);
    plan.labels[0] = {{"START"}, random_label(rng, false)};
    for (std::size_t i = 1; i <= n; ++i) plan.labels[i] = {random_label(rng, p % 3 == 0), random_label(rng, false)};
    plans.push_back(std::move(plan));
  }
  const auto dir = std::filesystem::temp_directory_path() / ("explica_measure_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"labels.jsonl", "labels.csv"}) {
    const auto path = dir / name;
    formats::write_label_file(path, plans, formats::label_file_format_of(path));
    const std::string output = test::shell_stdout(std::string(EXPLICA_BINARY) + " measure " + path.string());
    std::istringstream lines(output);
    std::string line;
    std::size_t k = 0;
    while (std::getline(lines, line)) {
      ASSERT_LT(k, plans.size());
      const auto j = nlohmann::json::parse(line);
      EXPECT_EQ(j.at("plan_id"), plans[k].plan_id);
      EXPECT_DOUBLE_EQ(j.at("theta").get<double>(), brute_theta(plans[k].labels)) << line;
      EXPECT_DOUBLE_EQ(j.at("beta").get<double>(), brute_beta(plans[k].labels)) << line;
      ++k;
    }
    EXPECT_EQ(k, plans.size()) << name;
  }
  const std::string csv = test::shell_stdout(std::string(EXPLICA_BINARY) + " measure --print csv " + (dir / "labels.jsonl").string());
  EXPECT_EQ(csv.rfind("plan_id,theta,beta\nplan-0,", 0), 0u) << csv.substr(0, 80);
  EXPECT_NE(std::system((std::string(EXPLICA_BINARY) + " measure " + (dir / "missing.jsonl").string() + " 2>/dev/null").c_str()), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace explica::stages::measures
