// The training data's compact storage (issue 26 item 1): sequences are kept as fixed-width (1-4 byte)
// attribute ids with only the values that differ from 1, and a model trained from it must be
// the bytes the old storage (4-byte ids, a double for every attribute of a weighted data set)
// gave.  The expected hashes below were made by the old storage's trainer (main at f6cebdb) from
// the same corpora; a change to them is a change of every model explica trains.
#include <gtest/gtest.h>

#include <cstdio>
#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "crf/trainer.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

// Items mixing binary attributes and real ones (negative, zero, an explicit 1.0, large).  With
// `padding`, a first sequence of one item with that many attributes makes every later id large
// (longer codes).
Dataset mixed_dataset(std::uint32_t seed, std::size_t sequences, std::size_t attributes, bool first_real,
                      std::size_t padding = 0) {
  std::mt19937 rng(seed);
  DatasetBuilder builder;
  const std::vector<std::string> labels{"A", "B", "C", "D", "E"};
  bool first = true;
  if (padding > 0) {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < padding; ++i) names.push_back("pad" + std::to_string(i));
    std::vector<NamedAttribute> item;
    for (const auto& n : names) item.push_back({n, 1.0});
    builder.add_item(item, "A");
    builder.end_sequence({}, "padding");
  }
  for (std::size_t s = 0; s < sequences; ++s) {
    const std::size_t length = 1 + rng() % 8;
    for (std::size_t t = 0; t < length; ++t) {
      std::vector<std::string> names;
      std::vector<NamedAttribute> item;
      const std::size_t k = 1 + rng() % 6;
      for (std::size_t i = 0; i < k; ++i) names.push_back("f" + std::to_string(rng() % attributes));
      names.push_back("bias");
      for (const auto& n : names) {
        double v = 1.0;
        switch (rng() % 8) {
          case 0: v = std::uniform_real_distribution<double>(-2.0, 2.0)(rng); break;
          case 1: v = 0.0; break;
          case 2: v = 1.0; break;
          case 3: v = 0.25 * double(1 + rng() % 12); break;
          default: break;
        }
        if (first && first_real) v = 0.5;
        first = false;
        item.push_back({n, v});
      }
      const std::size_t y = (std::hash<std::string>{}(names.front()) + t) % labels.size();
      builder.add_item(item, labels[y]);
    }
    builder.end_sequence({}, "g" + std::to_string(s % 4));
  }
  return builder.finish();
}

// FNV-1a over the weights' bytes (any change of any bit changes it).
std::uint64_t bytes_hash(const std::vector<double>& w) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto* p = reinterpret_cast<const unsigned char*>(w.data());
  for (std::size_t i = 0; i < w.size() * sizeof(double); ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

struct Outcome {
  std::uint64_t weights_hash = 0;
  std::uint64_t objective_bits = 0;
  int iterations = 0;
};

Outcome trained(const Dataset& data, const char* algorithm, unsigned threads, int iterations) {
  TrainerOptions options;
  options.algorithm = algorithm;
  options.max_iterations = iterations;
  options.threads = threads;
  TrainingReport report;
  const Model model = train(data, all_sequences(data), options, nullptr, &report);
  Outcome out;
  out.weights_hash = bytes_hash(model.weights());
  std::memcpy(&out.objective_bits, &report.objective, sizeof(double));
  out.iterations = report.iterations;
  return out;
}

struct Case {
  const char* name;
  Outcome expected;
};

void expect_outcome(const char* name, const Outcome& got, const Outcome& expected) {
  EXPECT_EQ(got.weights_hash, expected.weights_hash) << name;
  EXPECT_EQ(got.objective_bits, expected.objective_bits) << name;
  EXPECT_EQ(got.iterations, expected.iterations) << name;
  if (got.weights_hash == expected.weights_hash && got.objective_bits == expected.objective_bits) return;
  std::printf("  now: {\"%s\", {0x%016llxull, 0x%016llxull, %d}},\n", name,
              static_cast<unsigned long long>(got.weights_hash), static_cast<unsigned long long>(got.objective_bits),
              got.iterations);
}

TEST(CompactDataset, ModelsAreTheBytesOfTheOldStorage) {
  const Dataset binary = testing::random_dataset(11, 150, 9, 40, 4, false);
  const Dataset real = testing::random_dataset(12, 150, 9, 40, 4, true);
  const Dataset mixed = mixed_dataset(13, 200, 300, false);
  const Dataset mixed_first_real = mixed_dataset(14, 120, 20000, true);
  const Dataset wide = mixed_dataset(15, 80, 400, false, 17'000);  // ids past 2^14: three-byte codes
  expect_outcome("binary", trained(binary, Algorithm::lbfgs, 1, 30), {0xa9f088092c8cf7a1ull, 0x408cefb0b4c12566ull, 21});
  expect_outcome("real", trained(real, Algorithm::lbfgs, 1, 30), {0x7f975217d045f95dull, 0x408dfe6aeba04152ull, 18});
  expect_outcome("mixed", trained(mixed, Algorithm::lbfgs, 1, 30), {0x418fac9389269699ull, 0x4092820c47b577a6ull, 30});
  expect_outcome("mixed, 3 threads", trained(mixed, Algorithm::lbfgs, 3, 30), {0x418fac9389269699ull, 0x4092820c47b577a6ull, 30});
  expect_outcome("mixed, 6 threads", trained(mixed, Algorithm::lbfgs, 6, 30), {0x418fac9389269699ull, 0x4092820c47b577a6ull, 30});
  expect_outcome("mixed, newton", trained(mixed, Algorithm::newton, 2, 5), {0x0d6d723d2e9e7820ull, 0x40928201e6d13ff5ull, 5});
  expect_outcome("mixed, first value real", trained(mixed_first_real, Algorithm::lbfgs, 2, 30), {0xcb7b9abb122f78caull, 0x4084c957bd29d6f5ull, 30});
  expect_outcome("wide ids", trained(wide, Algorithm::lbfgs, 1, 20), {0xc99e5cb07e811340ull, 0x407a6ae8dba3161full, 20});
}

// Every item reads back as it was added: sequences of one-byte ids (all below 256), two-byte ids
// (below 65,536) and three-byte ids, values kept for the sequences that have one
// other than 1 (and 1 for the others).
TEST(CompactDataset, ItemsReadBackAsAdded) {
  DatasetBuilder builder;
  std::vector<std::vector<NamedAttribute>> added;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < 70'000; ++i) names.push_back("n" + std::to_string(i));
  std::mt19937 rng(7);
  // A first item with every name, in a shuffled order, so that later items meet ids of every size.
  std::shuffle(names.begin(), names.end(), rng);
  added.emplace_back();
  for (const auto& n : names) added.back().push_back({n, 1.0});
  builder.add_item(added.back(), "x");
  builder.end_sequence();
  for (std::size_t s = 0; s < 300; ++s) {
    const bool weighted = s % 3 == 0;
    for (std::size_t t = 0; t < 1 + s % 5; ++t) {
      std::vector<NamedAttribute> item;
      // Name i has id i (the first item interned them in order); a sequence's largest id picks
      // its format.
      const std::size_t range = s % 4 == 0 ? 200 : s % 4 == 1 ? 60'000 : names.size();
      for (std::size_t k = 0; k < 1 + rng() % 4; ++k)
        item.push_back({names[rng() % range], weighted && k == 0 ? 0.5 * double(rng() % 7) : 1.0});
      builder.add_item(item, "y");
      added.push_back(item);
    }
    builder.end_sequence();
  }
  const Dataset data = builder.finish();
  ASSERT_EQ(data.item_count(), added.size());
  std::size_t long_codes = 0, three_byte_codes = 0;
  for (std::size_t i = 0; i < added.size(); ++i) {
    const auto got = data.item_attributes(i);
    ASSERT_EQ(got.size(), added[i].size()) << "item " << i;
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(data.attributes.name(got[k].id), added[i][k].name) << "item " << i;
      EXPECT_EQ(got[k].value, added[i][k].value) << "item " << i;
      long_codes += got[k].id >= (1u << 14);
      three_byte_codes += got[k].id >= (1u << 16);
    }
  }
  EXPECT_GT(long_codes, 0u);
  EXPECT_GT(three_byte_codes, 0u);  // three-byte ids were exercised
  EXPECT_FALSE(data.binary());
}

// Each width's codes decode to the ids encoded, at the edges of every width (a data set with
// 2^24 attributes to reach the four-byte one would not fit a test).
TEST(CompactDataset, EveryIdWidthDecodesToTheIdsEncoded) {
  const std::vector<std::vector<std::uint32_t>> cases = {
      {0, 255, 7},
      {256, 0, 65'535},
      {65'536, 1, (1u << 24) - 1, 300},
      {1u << 24, 0, 0xffff'ffffu, 12'345'678, 255},
  };
  const std::uint64_t formats[] = {Dataset::kOneByte, Dataset::kTwoBytes, Dataset::kThreeBytes, Dataset::kFourBytes};
  for (std::size_t c = 0; c < cases.size(); ++c) {
    std::vector<std::uint8_t> codes = {0xAA};  // appended after what is there
    const std::uint64_t format = Dataset::encode_ids(cases[c], codes);
    EXPECT_EQ(format, formats[c]) << "case " << c;
    EXPECT_EQ(codes.size(), 1 + cases[c].size() * (c + 1)) << "case " << c;
    std::vector<std::uint32_t> back(cases[c].size());
    Dataset::decode_ids(format, codes.data() + 1, back.size(), back.data());
    EXPECT_EQ(back, cases[c]) << "case " << c;
  }
}

// What the storage costs a user: binary attributes about a byte and a half per occurrence
// (with the item offsets), where the old storage took 4, or 12 once any value differed from 1.
TEST(CompactDataset, BinaryAttributesCostLessThanTwoBytesEach) {
  DatasetBuilder builder;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < 100; ++i) names.push_back("a" + std::to_string(i));
  std::vector<NamedAttribute> item;
  for (std::size_t s = 0; s < 10'000; ++s) {
    for (std::size_t t = 0; t < 10; ++t) {
      item.clear();
      for (std::size_t k = 0; k < 30; ++k) item.push_back({names[(s + 7 * t + k) % names.size()], 1.0});
      builder.add_item(item, "y");
    }
    builder.end_sequence();
  }
  const Dataset data = builder.finish();
  EXPECT_TRUE(data.binary());
  EXPECT_LT(double(data.storage_bytes()) / double(data.attribute_occurrences()), 2.0)
      << data.storage_bytes() << " bytes for " << data.attribute_occurrences() << " occurrences";
}

}  // namespace
}  // namespace explica::crf
