// The online trainers (l2sgd, ap, pa, arow; crf/train_*.cpp) behind the trainer interface: each
// learns state and transition features, gives the same bytes for the same seed (and others for
// another), keeps disabled features at 0, reports holdout scores, and refuses what it cannot do.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "crf/trainer.hpp"
#include "crf/training_algorithm.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

Dataset learnable(std::uint32_t seed, std::size_t sequences) { return testing::learnable_dataset(seed, sequences); }

double accuracy(const Model& model, const Dataset& data, std::span<const std::uint32_t> sequences) {
  std::size_t correct = 0, total = 0;
  for (const auto s : sequences) {
    const auto y = model.tag(model.encode(data, s));
    for (std::size_t t = 0; t < y.size(); ++t, ++total)
      correct += model.label_name(y[t]) == data.labels.name(data.item_labels[data.sequence_begin[s] + t]);
  }
  return double(correct) / double(total);
}

class OnlineTrainer : public ::testing::TestWithParam<const char*> {};

TEST_P(OnlineTrainer, LearnsIsDeterministicAndKeepsDisabledFeaturesAtZero) {
  const Dataset data = learnable(3, 400);
  std::vector<std::uint32_t> train_part, test_part;
  for (std::uint32_t s = 0; s < data.sequence_count(); ++s) (s % 4 == 0 ? test_part : train_part).push_back(s);
  TrainerOptions options;
  set_trainer_option(options, "algorithm", GetParam());
  set_trainer_option(options, "max_iterations", "15");
  set_trainer_option(options, "feature.possible_transitions", "0");
  set_trainer_option(options, "feature.start_end", "0");
  TrainingReport report;
  const Model model = train(data, train_part, options, nullptr, &report);
  EXPECT_GT(accuracy(model, data, test_part), 0.97) << GetParam();
  EXPECT_EQ(report.algorithm, GetParam());
  EXPECT_GE(report.iterations, 1);
  // Disabled (START/END, unseen transitions) stay 0.
  const auto& index = model.index();
  for (std::size_t f = index.start_offset(); f < index.feature_count(); ++f) EXPECT_EQ(model.weights()[f], 0.0);
  // Same seed, same weights; another seed, other weights.
  const Model again = train(data, train_part, options);
  EXPECT_EQ(again.weights(), model.weights());
  set_trainer_option(options, "shuffle_seed", "7");
  const Model reseeded = train(data, train_part, options);
  EXPECT_NE(reseeded.weights(), model.weights());
}

TEST_P(OnlineTrainer, ReportsEveryEpochWithHoldoutScores) {
  const Dataset data = learnable(5, 120);
  std::vector<std::uint32_t> train_part, held;
  for (std::uint32_t s = 0; s < data.sequence_count(); ++s) (s % 5 == 0 ? held : train_part).push_back(s);
  TrainerOptions options;
  set_trainer_option(options, "algorithm", GetParam());
  set_trainer_option(options, "max_iterations", "4");
  options.holdout = held;
  std::vector<int> epochs;
  std::size_t items = 0;
  for (const auto s : held) items += data.sequence_length(s);
  options.on_iteration = [&](const TrainingProgress& p) {
    epochs.push_back(p.iteration);
    EXPECT_NE(p.holdout, nullptr);
    if (p.holdout) {
      EXPECT_EQ(p.holdout->items, items);
      EXPECT_LE(p.holdout->items_correct, items);
      std::size_t references = 0;
      for (const auto& l : p.holdout->labels) references += l.reference;
      EXPECT_EQ(references, items);
    }
    EXPECT_GT(p.feature_norm, 0);
    return true;
  };
  train(data, train_part, options);
  // l2sgd may stop on delta, arow after an epoch without a mistake (its epsilon test, <= 0).
  const std::string name = GetParam();
  ASSERT_FALSE(epochs.empty());
  for (std::size_t k = 0; k < epochs.size(); ++k) EXPECT_EQ(epochs[k], static_cast<int>(k) + 1);
  if (name == "ap" || name == "pa") {
    EXPECT_EQ(epochs.size(), 4u);
  }
  options.holdout = {train_part[0]};
  EXPECT_THROW(train(data, train_part, options), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, OnlineTrainer, ::testing::Values("l2sgd", "ap", "pa", "arow"),
                         [](const auto& param_info) { return std::string(param_info.param); });

TEST(OnlineTrainers, DefaultsAndRefusalsAreCrfsuites) {
  TrainerOptions o;
  set_trainer_option(o, "algorithm", "averaged-perceptron");
  EXPECT_EQ(o.algorithm, "ap");
  EXPECT_EQ(trainer_option_value(o, "max_iterations"), "100");
  EXPECT_EQ(trainer_option_value(o, "epsilon"), "0");
  EXPECT_THROW(set_trainer_option(o, "max_iterations", "0"), std::invalid_argument);
  set_trainer_option(o, "algorithm", "l2sgd");
  EXPECT_EQ(trainer_option_value(o, "max_iterations"), "1000");
  EXPECT_EQ(trainer_option_value(o, "delta"), "1e-06");
  EXPECT_EQ(trainer_option_value(o, "calibration.eta"), "0.1");
  EXPECT_THROW(set_trainer_option(o, "c2", "0"), std::invalid_argument);
  set_trainer_option(o, "algorithm", "pa");
  EXPECT_EQ(trainer_option_value(o, "type"), "1");
  EXPECT_THROW(set_trainer_option(o, "type", "3"), std::invalid_argument);
  set_trainer_option(o, "type", "2");
  set_trainer_option(o, "algorithm", "lbfgs");  // the shared and own options stay
  EXPECT_EQ(trainer_option_value(o, "type"), "2");
  EXPECT_EQ(trainer_option_value(o, "max_iterations"), "0");
  EXPECT_THROW(set_trainer_option(o, "algorithm", "sgd"), std::invalid_argument);
}

TEST(OnlineTrainers, MinimumFrequencyHoldsRareFeaturesAtZero) {
  const Dataset data = learnable(9, 200);
  TrainerOptions options;
  set_trainer_option(options, "max_iterations", "30");
  set_trainer_option(options, "feature.minfreq", "1000000");
  const Model model = train(data, all_sequences(data), options);
  for (std::size_t f = 0; f < model.index().state_count(); ++f) EXPECT_EQ(model.weights()[f], 0.0);
}

}  // namespace
}  // namespace explica::crf
