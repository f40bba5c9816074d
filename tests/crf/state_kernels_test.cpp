// The training kernels with dense rows (crf/state_kernels.hpp) give the bits of the plain sparse
// loops: state scores those of compute_state_scores, expected counts those of g[f] += v * p, for
// every mix of dense and sparse attributes, with and without prefetching and codes, label counts that fill the quads or not (and past the
// dense rows' limit), binary and real values (negative and zero ones: 0 * v = -0.0 lanes), and
// weights with signed zeros.  A difference here would be a different model file.
#include <gtest/gtest.h>

#include <random>

#include "crf/chain_inference.hpp"
#include "crf/state_kernels.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

struct Mix {
  const char* name;
  std::size_t all_dense_bytes;
  std::uint32_t features_per_quad;
};

constexpr Mix kMixes[] = {
    {"every attribute dense", ~std::size_t{0}, 1},
    {"the default choice", StateKernels::kAllDenseBytes, StateKernels::kFeaturesPerQuad},
    {"wide attributes dense, the rest sparse", 0, 1},
    {"half of the attributes dense", 0, 2},
    {"every attribute sparse", 0, 1000},
};

std::vector<double> weights_with_signed_zeros(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::vector<double> w(n);
  for (auto& x : w) {
    switch (rng() % 6) {
      case 0: x = 0.0; break;
      case 1: x = -0.0; break;
      default: x = std::uniform_real_distribution<double>(-2.0, 2.0)(rng); break;
    }
  }
  return w;
}

void expect_same_bits(const Dataset& data, const char* what) {
  const FeatureIndex index = build_feature_index(data, all_sequences(data), {});
  const std::uint32_t L = index.label_count;
  const std::vector<double> w = weights_with_signed_zeros(3, index.feature_count());
  std::mt19937 rng(4);
  // Each mix plain, then with prefetching and, where the slots fit them, codes (what the kernels
  // do above 1 MB of weights: CoNLL-2000).
  for (const bool large : {false, true})
  for (const Mix& mix : kMixes) {
    SCOPED_TRACE(large ? "prefetching, codes" : "plain");
    StateKernels kernels(index, mix.all_dense_bytes, mix.features_per_quad, large ? 0 : StateKernels::kPrefetchBytes);
    if (large && kernels.dense_attributes() > 0) {
      EXPECT_TRUE(kernels.coded());
    }
    kernels.set_weights(w);
    std::vector<double> g(index.feature_count(), 0.0), dense(kernels.dense_size(), 0.0);
    std::vector<double> g_expected(index.feature_count(), 0.0);
    std::vector<std::uint32_t> ids;
    std::vector<std::uint32_t> codes;
    for (std::size_t s = 0; s < data.sequence_count(); ++s) {
      const SequenceView view = sequence_view(data, s, ids);
      const std::size_t T = view.length();
      std::vector<double> expected(T * L), got(T * L);
      compute_state_scores(index, w, view, expected);
      SequenceView kernel_view = view;
      if (kernels.coded()) {
        codes.clear();
        for (std::size_t k = 0; k < ids.size(); ++k) codes.push_back(kernels.code(ids[k]));
        kernel_view.attribute_ids = codes.data();
      }
      kernels.scores(w, kernel_view, got.data());
      ASSERT_TRUE(testing::same_bytes(expected, got)) << what << ", " << mix.name << ", sequence " << s;
      std::vector<double> marginals(T * L);
      for (auto& p : marginals) p = rng() % 5 == 0 ? 0.0 : std::uniform_real_distribution<double>(0.0, 1.0)(rng);
      kernels.add_expectations(kernel_view, marginals.data(), g.data(), dense.data());
      const std::uint64_t origin = view.item_begin.front();
      for (std::size_t t = 0; t < T; ++t)
        for (auto k = view.item_begin[t] - origin; k < view.item_begin[t + 1] - origin; ++k) {
          const std::uint32_t a = view.attribute_ids[k];
          for (auto f = index.attribute_begin[a]; f < index.attribute_begin[a + 1]; ++f)
            g_expected[f] += (view.values ? view.values[k] : 1.0) * marginals[t * L + index.feature_label[f]];
        }
    }
    kernels.gather(dense.data(), g.data());
    EXPECT_TRUE(testing::same_bytes(g_expected, g)) << what << ", " << mix.name;
  }
}

TEST(StateKernels, DenseRowsGiveTheBitsOfTheSparseLoops) {
  // (seed, sequences, max length, attributes, labels, real values)
  expect_same_bits(testing::random_dataset(1, 60, 7, 12, 3, false), "3 labels, binary");
  expect_same_bits(testing::random_dataset(2, 60, 7, 12, 4, true), "4 labels, real values");
  expect_same_bits(testing::random_dataset(3, 80, 9, 30, 9, true), "9 labels, real values");
  expect_same_bits(testing::random_dataset(4, 80, 9, 30, 14, false), "14 labels, binary");
  expect_same_bits(testing::random_dataset(5, 120, 9, 40, 22, true), "22 labels, real values");
  expect_same_bits(testing::random_dataset(6, 120, 9, 40, 32, false), "32 labels, binary");
  expect_same_bits(testing::random_dataset(7, 120, 9, 40, 37, true), "37 labels (no dense rows), real values");
}

// The default choice on a small label set with few attributes is every attribute dense, and on a
// wide attribute set only the attributes with many features: what the figures in
// tests/bench/README.md were measured with.
TEST(StateKernels, DefaultChoiceIsAllDenseOnlyWhenTheRowsAreSmall) {
  const Dataset small = testing::random_dataset(8, 100, 5, 50, 14, false);
  const FeatureIndex small_index = build_feature_index(small, all_sequences(small), {});
  std::size_t covered = 0;
  for (std::size_t a = 0; a < small_index.attribute_count(); ++a)
    covered += small_index.attribute_begin[a + 1] > small_index.attribute_begin[a];
  EXPECT_EQ(StateKernels(small_index).dense_attributes(), covered);
  // 3,000 attributes x 4 quads of 32 bytes: 384 kB, past the all-dense limit.
  const Dataset wide = testing::random_dataset(9, 3000, 5, 3000, 14, false);
  const FeatureIndex wide_index = build_feature_index(wide, all_sequences(wide), {});
  const StateKernels kernels(wide_index);
  std::size_t wide_ones = 0;
  for (std::size_t a = 0; a < wide_index.attribute_count(); ++a)
    wide_ones += wide_index.attribute_begin[a + 1] - wide_index.attribute_begin[a] >= 4;
  EXPECT_GT(wide_ones, 0u);
  EXPECT_LT(wide_ones, wide_index.attribute_count());
  EXPECT_EQ(kernels.dense_attributes(), wide_ones);
}

}  // namespace
}  // namespace explica::crf
