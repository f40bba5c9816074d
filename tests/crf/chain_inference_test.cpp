// Forward-backward, marginals and Viterbi against brute-force enumeration of every label path.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "crf/chain_inference.hpp"
#include "crf/model.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

using testing::all_label_paths;
using testing::random_dataset;
using testing::random_model;

double log_sum_exp(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v) m = std::max(m, x);
  double s = 0;
  for (double x : v) s += std::exp(x - m);
  return m + std::log(s);
}

class BruteForce : public ::testing::TestWithParam<int> {};

TEST_P(BruteForce, PartitionMarginalsAndViterbiMatchEnumeration) {
  const int seed = GetParam();
  const Dataset data = random_dataset(seed, 6, 5, 7, 3, /*real_values=*/seed % 2 == 0);
  const Model model = random_model(data, seed + 100, 1.5);
  const std::uint32_t L = model.label_count();
  for (std::size_t s = 0; s < data.sequence_count(); ++s) {
    const EncodedSequence seq = model.encode(data, s);
    const std::size_t T = seq.length();
    const auto paths = all_label_paths(T, L);
    std::vector<double> scores;
    for (const auto& y : paths) scores.push_back(model.path_score(seq, y));
    const double log_z = log_sum_exp(scores);
    EXPECT_NEAR(model.log_partition(seq), log_z, 1e-9 * std::max(1.0, std::abs(log_z)));

    std::vector<double> brute_marginals(T * L, 0.0);
    std::size_t best = 0;
    for (std::size_t p = 0; p < paths.size(); ++p) {
      const double prob = std::exp(scores[p] - log_z);
      for (std::size_t t = 0; t < T; ++t) brute_marginals[t * L + paths[p][t]] += prob;
      if (scores[p] > scores[best]) best = p;
    }
    const auto marginals = model.marginals(seq);
    for (std::size_t k = 0; k < T * L; ++k) EXPECT_NEAR(marginals[k], brute_marginals[k], 1e-10);

    double viterbi_score = 0;
    const auto decoded = model.tag(seq, &viterbi_score);
    EXPECT_EQ(decoded, paths[best]);
    EXPECT_NEAR(viterbi_score, scores[best], 1e-9);
    EXPECT_NEAR(model.log_probability(seq, decoded), scores[best] - log_z, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(RandomModels, BruteForce, ::testing::Values(1, 2, 3, 4, 5, 6));

TEST(ForwardBackward, PairMarginalsMatchEnumeration) {
  const Dataset data = random_dataset(11, 3, 4, 5, 3, true);
  const Model model = random_model(data, 12, 1.0);
  const std::uint32_t L = model.label_count();
  for (std::size_t s = 0; s < data.sequence_count(); ++s) {
    const EncodedSequence seq = model.encode(data, s);
    const std::size_t T = seq.length();
    const auto paths = all_label_paths(T, L);
    std::vector<double> scores;
    for (const auto& y : paths) scores.push_back(model.path_score(seq, y));
    const double log_z = log_sum_exp(scores);
    std::vector<double> brute(L * L, 0.0);
    for (std::size_t p = 0; p < paths.size(); ++p)
      for (std::size_t t = 0; t + 1 < T; ++t) brute[paths[p][t] * L + paths[p][t + 1]] += std::exp(scores[p] - log_z);

    Workspace ws;
    ws.reserve(T, L);
    compute_state_scores(model.index(), model.weights(), seq.view(), ws.scores);
    std::vector<double> pair_sums(L * L, 0.0);
    forward_backward(model.tables(), T, ws, pair_sums);
    for (std::size_t k = 0; k < L * L; ++k) EXPECT_NEAR(pair_sums[k] * model.tables().transition[k], brute[k], 1e-10);
  }
}

TEST(ForwardBackward, StableOnThousandsOfItems) {
  // One long sequence with large weights: unscaled recursions would overflow after a few
  // hundred items.
  DatasetBuilder builder;
  for (int t = 0; t < 5000; ++t) {
    const std::string a = "a" + std::to_string(t % 7);  // NamedAttribute holds a view: keep the name alive
    std::vector<NamedAttribute> item{{a, 1.0}, {"b", 3.0}};
    builder.add_item(item, "y" + std::to_string(t % 4));
  }
  const Dataset data = builder.finish();
  const Model model = random_model(data, 7, 4.0);
  const EncodedSequence seq = model.encode(data, 0);
  const double log_z = model.log_partition(seq);
  EXPECT_TRUE(std::isfinite(log_z));
  const auto marginals = model.marginals(seq);
  const std::uint32_t L = model.label_count();
  for (std::size_t t = 0; t < seq.length(); t += 499) {
    double sum = 0;
    for (std::uint32_t j = 0; j < L; ++j) {
      EXPECT_TRUE(std::isfinite(marginals[t * L + j]));
      sum += marginals[t * L + j];
    }
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
  const auto best = model.tag(seq);
  const double lp = model.log_probability(seq, best);
  EXPECT_LE(lp, 0.0);
  EXPECT_TRUE(std::isfinite(lp));
}

TEST(Model, UnknownAttributesAreIgnored) {
  const Dataset data = random_dataset(3, 2, 3, 4, 2, false);
  const Model model = random_model(data, 4);
  EncodedSequence with_unknown, without;
  std::vector<NamedAttribute> item{{"a1", 1.0}, {"never-seen", 1.0}};
  std::vector<NamedAttribute> clean{{"a1", 1.0}};
  model.encode_item(item, with_unknown);
  model.encode_item(clean, without);
  EXPECT_EQ(model.tag(with_unknown), model.tag(without));
  EXPECT_EQ(with_unknown.attribute_ids, without.attribute_ids);
}

// The vectorised Viterbi step must decode exactly as the plain scan it replaced (the plans
// FF-EXPD writes depend on every maximum and tie): same sums, the smallest maximising label on
// ties, a NaN candidate never taken, for every label count around the vector widths, in every
// version this CPU runs.
// The pair-marginal sums kept in registers (a row block at a time) give the plain loop's bits:
// every (i, j) gets its additions in the loop's order.  next_factor holds exactly the T - 1 rows
// the caller's storage may hold (the sanitized build catches a read past them).
TEST(PairMarginalSums, EqualThePlainLoopBitForBit) {
  std::uint64_t state = 99;
  const auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (const std::uint32_t L : {1u, 2u, 3u, 4u, 5u, 9u, 14u, 23u, 32u, 37u}) {
    for (const std::size_t T : {std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{8}, std::size_t{41}}) {
      std::vector<double> alpha(T * L), next_factor((T - 1) * L), sums(std::size_t{L} * L);
      for (auto& x : alpha) x = uniform();
      for (auto& x : next_factor) x = uniform() * 3.0;
      for (auto& x : sums) x = uniform() * 100.0;  // sums of earlier chains
      std::vector<double> expected = sums;
      for (std::size_t t = T - 1; t-- > 0;)
        for (std::uint32_t i = 0; i < L; ++i)
          for (std::uint32_t j = 0; j < L; ++j) expected[i * L + j] += alpha[t * L + i] * next_factor[t * L + j];
      add_pair_marginal_sums(L, T, alpha.data(), next_factor.data(), sums);
      EXPECT_TRUE(testing::same_bytes(expected, sums)) << "L " << L << " T " << T;
    }
  }
}

// Forward-backward with vectors of 4 and (where AVX-512 runs) 8 doubles: the same log Z,
// marginals and pair sums, bit for bit, for every label count up to past the vectors' reach.
TEST(ForwardBackward, EveryVectorWidthGivesTheSameBits) {
  const auto versions = forward_backward_versions();
  if (versions.size() < 2) GTEST_SKIP() << "this CPU runs one version (no AVX-512)";
  std::uint64_t state = 7;
  const auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (std::uint32_t L = 1; L <= 34; ++L) {
    FeatureIndex index;
    index.label_count = L;
    std::vector<double> weights(index.feature_count());
    for (auto& x : weights) x = 4.0 * uniform() - 2.0;
    const TransitionTables tables = make_transition_tables(index, weights);
    for (const std::size_t T : {std::size_t{1}, std::size_t{2}, std::size_t{5}, std::size_t{17}}) {
      std::vector<double> scores(T * L);
      for (auto& x : scores) x = 6.0 * uniform() - 3.0;
      std::vector<std::vector<double>> marginals, sums;
      std::vector<double> log_z;
      for (const auto version : versions) {
        Workspace ws;
        ws.reserve(T, L);
        std::copy(scores.begin(), scores.end(), ws.scores.begin());
        std::vector<double> pair_sums(std::size_t{L} * L, 0.5);
        log_z.push_back(version(tables, T, ws, pair_sums));
        marginals.emplace_back(ws.marginals.begin(), ws.marginals.begin() + static_cast<std::ptrdiff_t>(T * L));
        sums.push_back(pair_sums);
      }
      for (std::size_t v = 1; v < versions.size(); ++v) {
        EXPECT_TRUE(testing::same_bytes(std::vector<double>{log_z[0]}, std::vector<double>{log_z[v]})) << "L " << L << " T " << T;
        EXPECT_TRUE(testing::same_bytes(marginals[0], marginals[v])) << "L " << L << " T " << T;
        EXPECT_TRUE(testing::same_bytes(sums[0], sums[v])) << "L " << L << " T " << T;
      }
    }
  }
}

TEST(ViterbiStep, EqualsThePlainScanBitForBit) {
  std::uint64_t state = 12345;
  const auto next_random = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 33;
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (std::uint32_t L = 1; L <= 23; ++L) {
    for (int trial = 0; trial < 50; ++trial) {
      // Values from a small set so that ties are common; now and then an infinity or a NaN.
      const auto value = [&] {
        const auto r = next_random() % 40;
        if (r == 0) return -inf;
        if (r == 1 && trial % 5 == 0) return std::numeric_limits<double>::quiet_NaN();
        return 0.25 * static_cast<double>(r % 7) - 0.5;
      };
      FeatureIndex index;  // no state features: the weights are the transitions, START, END
      index.label_count = L;
      std::vector<double> weights(index.feature_count(), 0.0);
      for (std::size_t k = 0; k < std::size_t{L} * L; ++k) weights[index.transition_offset() + k] = value();
      const TransitionTables tables = make_transition_tables(index, weights);
      std::vector<double> previous(L), scores(L), next(L);
      std::vector<std::uint32_t> back(L);
      for (auto& v : previous) v = value();
      for (auto& v : scores) v = value();
      std::vector<ViterbiStepFunction> versions = viterbi_step_versions();
      versions.push_back(viterbi_step);  // the one the loader chose
      for (const ViterbiStepFunction step : versions) {
        std::fill(next.begin(), next.end(), 12345.0);  // each version must write every label
        std::fill(back.begin(), back.end(), 999u);
        step(tables, previous.data(), scores.data(), next.data(), back.data());
        for (std::uint32_t j = 0; j < L; ++j) {
          double best = previous[0] + tables.log_transition[j];
          std::uint32_t label = 0;
          for (std::uint32_t i = 1; i < L; ++i) {
            const double c = previous[i] + tables.log_transition[i * L + j];
            if (c > best) best = c, label = i;
          }
          const double expected = best + scores[j];
          EXPECT_EQ(back[j], label) << "L " << L << " trial " << trial << " j " << j;
          if (std::isnan(expected)) {
            EXPECT_TRUE(std::isnan(next[j]));
          } else {
            EXPECT_EQ(next[j], expected) << "L " << L << " trial " << trial << " j " << j;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace explica::crf
