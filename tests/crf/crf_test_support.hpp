#pragma once
// Small random CRFs and data sets for the crf tests.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/model.hpp"

namespace explica::crf::testing {

// `sequences` sequences of lengths 1..max_length over `attributes` attribute names and
// `labels` labels, items with 1-3 attributes, real values when `real_values`.
// Bit-for-bit equal (determinism promises the same model bytes, not merely close numbers).
inline ::testing::AssertionResult same_bytes(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes " << a.size() << " and " << b.size();
  if (std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) != 0)
    return ::testing::AssertionFailure() << "same size " << a.size() << ", different bytes";
  return ::testing::AssertionSuccess();
}

// Label = the attribute's letter, except that an "x" item is labelled X after an "a" and Y
// otherwise: only the transition weights can tell X from Y.
inline Dataset learnable_dataset(std::uint32_t seed, std::size_t sequences) {
  std::mt19937 rng(seed);
  DatasetBuilder builder;
  const std::vector<std::string> letters{"a", "b", "c"};
  for (std::size_t s = 0; s < sequences; ++s) {
    std::string previous = "a";
    const std::size_t length = 2 + rng() % 6;
    for (std::size_t t = 0; t < length; ++t) {
      std::string label, attribute;
      if (t > 0 && rng() % 3 == 0) {
        attribute = "x";
        label = previous == "a" ? "X" : "Y";
      } else {
        label = letters[rng() % 3];
        attribute = "is_" + label;
      }
      std::vector<NamedAttribute> item{{attribute, 1.0}, {"bias", 1.0}};
      builder.add_item(item, label);
      previous = label;
    }
    builder.end_sequence("s" + std::to_string(s), "g" + std::to_string(s % 7));
  }
  return builder.finish();
}

inline Dataset random_dataset(std::uint32_t seed, std::size_t sequences, std::size_t max_length,
                              std::size_t attributes, std::size_t labels, bool real_values) {
  std::mt19937 rng(seed);
  DatasetBuilder builder;
  std::vector<std::string> names;
  for (std::size_t a = 0; a < attributes; ++a) names.push_back("a" + std::to_string(a));
  for (std::size_t s = 0; s < sequences; ++s) {
    const std::size_t length = 1 + rng() % max_length;
    for (std::size_t t = 0; t < length; ++t) {
      std::vector<NamedAttribute> item;
      const std::size_t k = 1 + rng() % 3;
      for (std::size_t i = 0; i < k; ++i) {
        const double v = real_values ? std::uniform_real_distribution<double>(-1.5, 2.0)(rng) : 1.0;
        item.push_back({names[rng() % attributes], v});
      }
      builder.add_item(item, "y" + std::to_string(rng() % labels));
    }
    builder.end_sequence({}, "g" + std::to_string(s % 5));
  }
  return builder.finish();
}

inline std::vector<double> random_weights(std::uint32_t seed, std::size_t n, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, scale);
  std::vector<double> w(n);
  for (auto& x : w) x = normal(rng);
  return w;
}

// A model over all (attribute, label) pairs of `data`, with random weights.
inline Model random_model(const Dataset& data, std::uint32_t seed, double scale = 1.0) {
  FeatureOptions all;
  all.all_state_pairs = true;
  FeatureIndex index = build_feature_index(data, all_sequences(data), all);
  std::vector<double> w = random_weights(seed, index.feature_count(), scale);
  return Model(data.attributes, data.labels, std::move(index), std::move(w));
}

// Rosenbrock's function (1 - x0)^2 + 100 (x1 - x0^2)^2 and its gradient; minimum 0 at (1, 1).
inline double rosenbrock(std::span<const double> x, std::span<double> g) {
  const double a = 1 - x[0], b = x[1] - x[0] * x[0];
  g[0] = -2 * a - 400 * x[0] * b;
  g[1] = 200 * b;
  return a * a + 100 * b * b;
}

// Every label sequence of length T over L labels.
inline std::vector<std::vector<std::uint32_t>> all_label_paths(std::size_t T, std::uint32_t L) {
  std::size_t total = 1;
  for (std::size_t t = 0; t < T; ++t) total *= L;
  std::vector<std::vector<std::uint32_t>> paths(total, std::vector<std::uint32_t>(T));
  for (std::size_t index = 0; index < total; ++index) {
    std::size_t rest = index;
    for (std::size_t t = T; t-- > 0;) {
      paths[index][t] = static_cast<std::uint32_t>(rest % L);
      rest /= L;
    }
  }
  return paths;
}

}  // namespace explica::crf::testing
