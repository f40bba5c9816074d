// Training end to end on small data: it learns, it is deterministic, it resumes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>

#include "crf/model_file.hpp"
#include "crf/state_kernels.hpp"
#include "crf/trainer.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

using testing::learnable_dataset;

double accuracy(const Model& model, const Dataset& data) {
  std::size_t correct = 0;
  for (std::size_t s = 0; s < data.sequence_count(); ++s) {
    const auto y = model.tag(model.encode(data, s));
    for (std::size_t t = 0; t < y.size(); ++t)
      correct += model.label_name(y[t]) == data.labels.name(data.item_labels[data.sequence_begin[s] + t]);
  }
  return double(correct) / double(data.item_count());
}

TEST(Train, LearnsStateAndTransitionFeatures) {
  const Dataset train_data = learnable_dataset(1, 300);
  const Dataset test_data = learnable_dataset(2, 100);
  TrainerOptions options;
  options.c2 = 0.01;
  TrainingReport report;
  const Model model = train(train_data, all_sequences(train_data), options, nullptr, &report);
  EXPECT_GT(report.iterations, 3);
  EXPECT_GT(accuracy(model, train_data), 0.97) << report.iterations << " iterations, stop " << report.stop_reason;
  EXPECT_GT(accuracy(model, test_data), 0.97);
}

// Issue 15 item 9: a model trained on a 2-core laptop and on a 16-core node is the same file,
// for both trainers (the thread count is not part of a dataset's identity).
class SameModelForAnyThreadCount : public ::testing::TestWithParam<const char*> {};

TEST_P(SameModelForAnyThreadCount, WeightsObjectiveAndFileBytes) {
  // Long enough that 16 threads each get several chains and every block differs.
  const Dataset data = testing::random_dataset(3, 120, 9, 12, 4, true);
  TrainerOptions options;
  options.algorithm = GetParam();
  options.max_iterations = std::string_view(GetParam()) == Algorithm::lbfgs ? 25 : 6;
  options.threads = 1;
  TrainingReport reference_report;
  const Model one = train(data, all_sequences(data), options, nullptr, &reference_report);
  const auto file_bytes = [&](const Model& model, const TrainingReport& report) {
    const auto path = std::filesystem::temp_directory_path() /
                      ("explica_crf_threads_" + std::to_string(::getpid()) + ".model");
    save_model(path, model, report.key_values(options));
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove(path);
    return bytes;
  };
  const std::string reference_file = file_bytes(one, reference_report);
  for (const unsigned threads : {1u, 2u, 3u, 5u, 8u, 16u}) {
    options.threads = threads;
    TrainingReport report;
    const Model many = train(data, all_sequences(data), options, nullptr, &report);
    EXPECT_TRUE(testing::same_bytes(one.weights(), many.weights())) << threads << " threads";
    EXPECT_EQ(std::memcmp(&report.objective, &reference_report.objective, sizeof(double)), 0) << threads << " threads";
    EXPECT_EQ(report.iterations, reference_report.iterations) << threads << " threads";
    EXPECT_TRUE(file_bytes(many, report) == reference_file) << threads << " threads: model files differ";
  }
}

INSTANTIATE_TEST_SUITE_P(LbfgsAndNewton, SameModelForAnyThreadCount,
                         ::testing::Values(Algorithm::lbfgs, Algorithm::newton),
                         [](const auto& param_info) { return std::string(param_info.param); });

// The same where the weights leave the caches and the kernels take codes instead of attribute
// ids (crf/state_kernels.hpp; CoNLL-2000's case): 1 thread, 2 (the blocks path) and 6 (the
// per-chain path) give the same weights and objective.
TEST(Train, SameModelForAnyThreadCountWithKernelCodes) {
  std::mt19937 rng(11);
  DatasetBuilder builder;
  for (std::size_t s = 0; s < 40'000; ++s) {
    for (std::size_t t = 0, T = 1 + rng() % 9; t < T; ++t) {
      // One of 40 frequent attributes (dense rows) and two of 200,000 rare ones (sparse).
      const std::string names[] = {"f" + std::to_string(rng() % 40), "r" + std::to_string(rng() % 200'000),
                                   "r" + std::to_string(rng() % 200'000)};
      const std::vector<NamedAttribute> item = {{names[0], 1.0}, {names[1], 1.0}, {names[2], 1.0}};
      builder.add_item(item, "y" + std::to_string(rng() % 23));
    }
    builder.end_sequence();
  }
  const Dataset data = builder.finish();
  const FeatureIndex index = build_feature_index(data, all_sequences(data), {});
  ASSERT_TRUE(StateKernels(index).coded()) << index.state_count() << " state features";
  TrainerOptions options;
  options.max_iterations = 3;
  TrainingReport reference;
  options.threads = 1;
  const Model one = train(data, all_sequences(data), options, nullptr, &reference);
  for (const unsigned threads : {2u, 6u}) {
    options.threads = threads;
    TrainingReport report;
    const Model many = train(data, all_sequences(data), options, nullptr, &report);
    EXPECT_TRUE(testing::same_bytes(one.weights(), many.weights())) << threads << " threads";
    EXPECT_EQ(std::memcmp(&report.objective, &reference.objective, sizeof(double)), 0) << threads << " threads";
  }
}

TEST(Train, ResumingStartsFromThePreviousModel) {
  const Dataset data = testing::random_dataset(4, 50, 6, 8, 3, false);
  TrainerOptions options;
  options.max_iterations = 5;
  TrainingReport first, resumed, fresh;
  const Model partial = train(data, all_sequences(data), options, nullptr, &first);
  options.max_iterations = 1;
  std::vector<double> objectives;
  options.on_iteration = [&](const TrainingProgress& p) {
    objectives.push_back(p.objective);
    return true;
  };
  train(data, all_sequences(data), options, &partial, &resumed);
  train(data, all_sequences(data), options, nullptr, &fresh);
  // One iteration from the 5-iteration model is better than one from scratch and no worse
  // than where it started.
  EXPECT_LT(resumed.objective, fresh.objective);
  EXPECT_LE(resumed.objective, first.objective + 1e-9);
}

TEST(Train, OwlQnGivesSparseModels) {
  const Dataset data = testing::random_dataset(5, 80, 6, 20, 3, false);
  TrainerOptions l2, l1;
  l1.c1 = 1.0;
  l1.c2 = 0;
  TrainingReport r2, r1;
  const Model dense = train(data, all_sequences(data), l2, nullptr, &r2);
  const Model sparse = train(data, all_sequences(data), l1, nullptr, &r1);
  EXPECT_EQ(r1.algorithm, "owlqn");
  EXPECT_LT(sparse.active_features(), dense.active_features() / 2);
}

TEST(TrainerOptions, CrfsuiteNamesAreAcceptedAndTyposRejected) {
  TrainerOptions o;
  set_trainer_option(o, "c2", "0.5");
  set_trainer_option(o, "feature.possible_states", "1");
  set_trainer_option(o, "num_memories", "10");
  EXPECT_EQ(o.c2, 0.5);
  EXPECT_TRUE(o.features.all_state_pairs);
  EXPECT_EQ(o.memory, 10);
  EXPECT_THROW(set_trainer_option(o, "c3", "1"), std::invalid_argument);
  EXPECT_THROW(set_trainer_option(o, "c2", "one"), std::invalid_argument);
  EXPECT_THROW(set_trainer_option(o, "c2", "-1"), std::invalid_argument);
}

std::string option_error(const std::string& name, const std::string& value) {
  TrainerOptions o;
  const TrainerOptions before = o;
  try {
    set_trainer_option(o, name, value);
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(o.c2, before.c2);  // left as it was
    return e.what();
  }
  return "accepted";
}

TEST(TrainerOptions, NonFiniteAndOutOfRangeValuesAreRefusedByName) {
  EXPECT_EQ(option_error("c2", "nan"), "trainer option c2 = nan: must be a finite number >= 0");
  EXPECT_EQ(option_error("c2", "inf"), "trainer option c2 = inf: must be a finite number >= 0");
  EXPECT_EQ(option_error("c1", "-0.5"), "trainer option c1 = -0.5: must be a finite number >= 0");
  // epsilon 0 is CRFsuite's default of its online trainers (and liblbfgs takes it).
  EXPECT_EQ(option_error("epsilon", "0"), "accepted");
  EXPECT_EQ(option_error("epsilon", "-1"), "trainer option epsilon = -1: must be a finite number >= 0");
  EXPECT_EQ(option_error("epsilon", "nan"), "trainer option epsilon = nan: must be a finite number >= 0");
  EXPECT_EQ(option_error("delta", "-1e-5"), "trainer option delta = -1e-05: must be a finite number >= 0");
  EXPECT_EQ(option_error("max_iterations", "-1"), "trainer option max_iterations = -1: must be between 0 and 2147483647");
  EXPECT_EQ(option_error("max_iterations", "99999999999"), "option max_iterations: '99999999999' is out of range");
  EXPECT_EQ(option_error("num_memories", "0"), "trainer option num_memories = 0: must be between 1 and 1024");
  EXPECT_EQ(option_error("num_memories", "100000000"), "trainer option num_memories = 100000000: must be between 1 and 1024");
  EXPECT_EQ(option_error("period", "0"), "trainer option period = 0: must be between 1 and 1000000");
  EXPECT_EQ(option_error("max_linesearch", "0"), "trainer option max_linesearch = 0: must be between 1 and 10000");
  EXPECT_EQ(option_error("cg_tolerance", "nan"),
            "trainer option cg_tolerance = nan: must be a number between 0 and 1 (both excluded)");
  EXPECT_EQ(option_error("feature.start_end", "2"), "option feature.start_end: 0 or 1 (got '2')");
  EXPECT_EQ(option_error("c2", ""), "option c2: not a number: ''");
  EXPECT_EQ(option_error("c2", "0"), "accepted");
  EXPECT_EQ(option_error("max_iterations", "0"), "accepted");
}

TEST(Train, RefusesBadOptionsSetDirectlyBeforeTraining) {
  const Dataset data = learnable_dataset(3, 20);
  TrainerOptions o;
  o.c2 = std::numeric_limits<double>::quiet_NaN();
  try {
    train(data, all_sequences(data), o);
    FAIL() << "trained with c2 = nan";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "trainer option c2 = nan: must be a finite number >= 0");
  }
  o = TrainerOptions{};
  o.epsilon = -1;
  EXPECT_THROW(train(data, all_sequences(data), o), std::invalid_argument);
}

TEST(Train, RefusesNonFiniteAttributeValues) {
  DatasetBuilder builder;
  std::vector<NamedAttribute> item{{"bias", 1.0}, {"w", std::numeric_limits<double>::infinity()}};
  builder.add_item(item, "A");
  builder.end_sequence("s0");
  const Dataset data = builder.finish();
  try {
    train(data, all_sequences(data), TrainerOptions{});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "sequence 's0': attribute 'w' has the value inf, which is not finite");
  }
}

}  // namespace
}  // namespace explica::crf
