// The training objective: gradient against central finite differences, and bit-identical
// results for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "crf/chain_objective.hpp"
#include "crf/feature_index.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

using testing::random_dataset;
using testing::random_weights;

class GradientCheck : public ::testing::TestWithParam<bool> {};

TEST_P(GradientCheck, MatchesFiniteDifferences) {
  const bool all_pairs = GetParam();
  const Dataset data = random_dataset(21, 12, 6, 6, 3, /*real_values=*/true);
  FeatureOptions features;
  features.all_state_pairs = all_pairs;
  const FeatureIndex index = build_feature_index(data, all_sequences(data), features);
  ChainObjective objective(data, all_sequences(data), index, /*c2=*/0.3, /*threads=*/1);
  std::vector<double> w = random_weights(22, objective.dimension(), 0.5);
  std::vector<double> g(w.size()), scratch(w.size());
  objective.evaluate(w, g);
  for (std::size_t f = 0; f < w.size(); ++f) {
    const double h = 1e-5;
    const double saved = w[f];
    w[f] = saved + h;
    const double up = objective.evaluate(w, scratch);
    w[f] = saved - h;
    const double down = objective.evaluate(w, scratch);
    w[f] = saved;
    EXPECT_NEAR(g[f], (up - down) / (2 * h), 1e-5 * std::max(1.0, std::abs(g[f]))) << "feature " << f;
  }
}

INSTANTIATE_TEST_SUITE_P(SeenAndAllPairs, GradientCheck, ::testing::Values(false, true));

TEST(ChainObjective, ValueIsNegativeLogLikelihoodPlusL2) {
  const Dataset data = random_dataset(5, 4, 4, 5, 3, false);
  const FeatureIndex index = build_feature_index(data, all_sequences(data), {});
  std::vector<double> w(index.feature_count(), 0.0);
  std::vector<double> g(w.size());
  ChainObjective objective(data, all_sequences(data), index, 2.0, 1);
  // At w = 0 every path is equally likely: NLL = items * log L.
  const double f = objective.evaluate(w, g);
  EXPECT_NEAR(f, double(data.item_count()) * std::log(double(data.labels.size())), 1e-9);
  // The L2 term is c2 * |w|^2 (CRFsuite's definition).
  w.assign(w.size(), 0.0);
  w[0] = 3.0;
  ChainObjective zero_data(data, {}, index, 2.0, 1);
  EXPECT_NEAR(zero_data.evaluate(w, g), 2.0 * 9.0, 1e-12);
  EXPECT_NEAR(g[0], 2 * 2.0 * 3.0, 1e-12);
}

// Any thread count, not only 1-4: past four threads the chains and the sums run in two phases
// (crf/chain_objective.hpp), which must add in the same order as one thread does.
TEST(ChainObjective, SameBitsForAnyThreadCount) {
  const Dataset data = random_dataset(8, 40, 7, 9, 4, true);
  const FeatureIndex index = build_feature_index(data, all_sequences(data), {});
  const std::vector<double> w = random_weights(9, index.feature_count(), 0.7);
  std::vector<double> reference_gradient(w.size());
  ChainObjective one(data, all_sequences(data), index, 1.0, 1);
  const double reference = one.evaluate(w, reference_gradient);
  for (unsigned threads : {2u, 3u, 4u, 5u, 6u, 8u, 16u, 33u}) {
    ChainObjective many(data, all_sequences(data), index, 1.0, threads);
    std::vector<double> gradient(w.size());
    const double value = many.evaluate(w, gradient);
    EXPECT_EQ(std::memcmp(&value, &reference, sizeof value), 0) << threads << " threads";
    EXPECT_TRUE(testing::same_bytes(gradient, reference_gradient)) << threads << " threads";
    // A second evaluation at another point reuses the kept per-chain arrays.
    const std::vector<double> w2 = random_weights(10, index.feature_count(), 0.3);
    std::vector<double> g1(w.size()), g2(w.size());
    const double f1 = one.evaluate(w2, g1), f2 = many.evaluate(w2, g2);
    EXPECT_EQ(std::memcmp(&f1, &f2, sizeof f1), 0) << threads << " threads, second point";
    EXPECT_TRUE(testing::same_bytes(g1, g2)) << threads << " threads, second point";
  }
}

}  // namespace
}  // namespace explica::crf

namespace explica::crf {
namespace {

TEST(ChainObjective, DisabledFeaturesGetNoGradient) {
  const Dataset data = testing::random_dataset(12, 10, 5, 6, 4, false);
  FeatureOptions crfsuite_like;
  crfsuite_like.all_transitions = false;
  crfsuite_like.start_end_transitions = false;
  const FeatureIndex index = build_feature_index(data, all_sequences(data), crfsuite_like);
  const auto disabled = disabled_features(data, all_sequences(data), index, crfsuite_like);
  EXPECT_GE(disabled.size(), 2u * index.label_count);
  ChainObjective objective(data, all_sequences(data), index, 1.0, 1, disabled);
  std::vector<double> w(index.feature_count(), 0.0), g(w.size());
  objective.evaluate(w, g);
  for (const auto f : disabled) EXPECT_EQ(g[f], 0.0) << f;
}

}  // namespace
}  // namespace explica::crf
