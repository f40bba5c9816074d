// Uncertainty sampling's numbers (stages/label_uncertainty.hpp) against brute force: every label
// path of a short sequence enumerated, its probability from the model, the two best paths, the
// marginals' entropy; and the density weight that keeps an odd plan from being picked first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "crf/trainer.hpp"
#include "stages/label_uncertainty.hpp"

namespace explica::stages {
namespace {

// A small model over three labels from a few sequences whose labels follow their attributes loosely.
crf::Model small_model() {
  crf::DatasetBuilder b;
  const char* rows[][2] = {{"x=a", "A"}, {"x=b", "B"}, {"x=a", "A"}, {"x=c", "C"}, {"x=b", "A"}, {"x=c", "B"},
                           {"x=a", "C"}, {"x=b", "B"}, {"x=c", "C"}, {"x=a", "A"}, {"x=b", "C"}, {"x=c", "C"}};
  for (int s = 0; s < 4; ++s) {
    for (int t = 0; t < 3; ++t) {
      const auto& r = rows[3 * s + t];
      const crf::NamedAttribute a{r[0], 1.0};
      b.add_item(std::span<const crf::NamedAttribute>(&a, 1), r[1]);
    }
    b.end_sequence("s" + std::to_string(s));
  }
  const crf::Dataset data = b.finish();
  crf::TrainerOptions options;
  options.c2 = 0.5;
  return crf::train(data, crf::all_sequences(data), options);
}

crf::EncodedSequence sequence_of(const crf::Model& model, const std::vector<std::string>& xs) {
  crf::EncodedSequence seq;
  for (const auto& x : xs) {
    const crf::NamedAttribute a{x, 1.0};
    model.encode_item(std::span<const crf::NamedAttribute>(&a, 1), seq);
  }
  return seq;
}

TEST(LabelUncertainty, MeasuresEqualTheirDefinitionsByEnumeratingEveryPath) {
  const crf::Model model = small_model();
  const std::uint32_t L = model.label_count();
  ASSERT_EQ(L, 3u);
  const crf::EncodedSequence seq = sequence_of(model, {"x=a", "x=c", "x=b", "x=b"});
  const std::size_t T = seq.length();
  std::vector<double> probabilities;
  std::vector<double> marginal(T * L, 0.0);
  std::vector<std::uint32_t> path(T, 0);
  std::function<void(std::size_t)> walk = [&](std::size_t t) {
    if (t == T) {
      const double p = std::exp(model.log_probability(seq, path));
      probabilities.push_back(p);
      for (std::size_t k = 0; k < T; ++k) marginal[k * L + path[k]] += p;
      return;
    }
    for (std::uint32_t j = 0; j < L; ++j) {
      path[t] = j;
      walk(t + 1);
    }
  };
  walk(0);
  std::sort(probabilities.rbegin(), probabilities.rend());
  double total = 0;
  for (double p : probabilities) total += p;
  ASSERT_NEAR(total, 1.0, 1e-9);

  EXPECT_NEAR(sequence_uncertainty(model, seq, UncertaintyMeasure::least_confidence), 1 - probabilities[0], 1e-9);
  EXPECT_NEAR(sequence_uncertainty(model, seq, UncertaintyMeasure::margin), 1 - (probabilities[0] - probabilities[1]),
              1e-9);
  double entropy = 0;
  for (double q : marginal)
    if (q > 0) entropy -= q * std::log(q);
  EXPECT_NEAR(sequence_uncertainty(model, seq, UncertaintyMeasure::entropy), entropy / static_cast<double>(T), 1e-9);
  const auto [first, second] = two_best_path_scores(model, seq);
  const double log_z = model.log_partition(seq);
  EXPECT_NEAR(std::exp(first - log_z), probabilities[0], 1e-9);
  EXPECT_NEAR(std::exp(second - log_z), probabilities[1], 1e-9);
  EXPECT_THROW(parse_uncertainty_measure("variance"), std::invalid_argument);
}

TEST(LabelUncertainty, TheDensityWeightPutsATypicalPlanBeforeAnEquallyUncertainOutlier) {
  // Pool: four plans alike (x=a x=b), one odd plan (y=z only), which the model is least sure of
  // because it has never seen its attribute; the density tells the odd one out.
  crf::DatasetBuilder b;
  auto add = [&](std::vector<std::string> xs, const std::string& id) {
    for (const auto& x : xs) {
      const crf::NamedAttribute a{x, 1.0};
      b.add_item(std::span<const crf::NamedAttribute>(&a, 1), "");
    }
    b.end_sequence(id);
  };
  add({"y=z", "y=z"}, "odd");
  for (int k = 0; k < 4; ++k) add({"x=a", "x=b"}, "typical" + std::to_string(k));
  const crf::Dataset pool = b.finish();
  const std::vector<double> density = pool_density(pool);
  ASSERT_EQ(density.size(), 5u);
  EXPECT_NEAR(density[0], 0.0, 1e-12);  // shares no attribute with any other plan
  for (int k = 1; k < 5; ++k) EXPECT_NEAR(density[k], 0.75, 1e-12) << k;  // like 3 of its 4 others
  const crf::Model model = small_model();  // knows x=a and x=b, never saw y=z
  const std::vector<std::uint32_t> all = {0, 1, 2, 3, 4};
  const auto plain = rank_by_uncertainty(model, pool, all, UncertaintyMeasure::entropy, {}, 0);
  const auto weighted = rank_by_uncertainty(model, pool, all, UncertaintyMeasure::entropy, density, 1);
  EXPECT_EQ(plain.front().sequence, 0u) << "the odd plan is the one the model knows least";
  EXPECT_NE(weighted.front().sequence, 0u) << "with the density weight a typical plan comes first";
  EXPECT_EQ(weighted.back().sequence, 0u);
  // Equal scores keep the pool's order.
  for (std::size_t k = 1; k + 1 < plain.size(); ++k) {
    if (plain[k].score == plain[k + 1].score) {
      EXPECT_LT(plain[k].sequence, plain[k + 1].sequence);
    }
  }
}

}  // namespace
}  // namespace explica::stages
