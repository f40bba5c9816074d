// conlleval's chunk counting and the per-label scores.
#include <gtest/gtest.h>

#include "crf/labels.hpp"
#include "crf/metrics.hpp"

namespace explica::crf {
namespace {

TEST(ConllChunks, CountsChunksWithMatchingTypeAndBoundaries) {
  // gold: [NP He] [VP reckons] [NP the current account deficit] O
  const std::vector<std::string> gold{"B-NP", "B-VP", "B-NP", "I-NP", "I-NP", "I-NP", "O"};
  // guess: right NP, VP wrong type, NP boundary wrong (split in two)
  const std::vector<std::string> guess{"B-NP", "B-PP", "B-NP", "I-NP", "B-NP", "I-NP", "O"};
  const ChunkScore c = conll_chunks(gold, guess);
  EXPECT_EQ(c.gold, 3u);
  EXPECT_EQ(c.predicted, 4u);
  EXPECT_EQ(c.correct, 1u);
  EXPECT_EQ(conll_chunks(gold, gold).correct, 3u);
}

TEST(ConllChunks, AnIAfterOStartsAChunkAsConllevalDoes) {
  const std::vector<std::string> gold{"O", "I-NP", "I-NP"};
  const std::vector<std::string> guess{"O", "B-NP", "I-NP"};
  const ChunkScore c = conll_chunks(gold, guess);
  EXPECT_EQ(c.gold, 1u);
  EXPECT_EQ(c.correct, 1u);
}

TEST(TaggingEvaluator, AccuracyAndPerLabelScores) {
  TaggingEvaluator e;
  e.add({"A", "B", "B"}, {"A", "A", "B"});
  e.add({"C"}, {"C"});
  EXPECT_EQ(e.items(), 4u);
  EXPECT_DOUBLE_EQ(e.accuracy(), 0.75);
  EXPECT_EQ(e.correct_sequences(), 1u);
  const LabelScore& a = e.labels().at("A");
  EXPECT_DOUBLE_EQ(a.precision(), 0.5);
  EXPECT_DOUBLE_EQ(a.recall(), 1.0);
  EXPECT_DOUBLE_EQ(e.labels().at("B").recall(), 0.5);
}

TEST(Labels, SetsAreCanonicalAndPairsRoundTrip) {
  EXPECT_EQ(label_set({"S", "C", "S"}), "C+S");
  EXPECT_EQ(label_set({}), "-");
  EXPECT_EQ(split_label_set("C+S"), (std::vector<std::string>{"C", "S"}));
  EXPECT_TRUE(split_label_set("-").empty());
  EXPECT_EQ(pair_label({"C"}, {}), "C>-");
  const auto [current, next] = split_pair_label("C+O>S");
  EXPECT_EQ(current, (std::vector<std::string>{"C", "O"}));
  EXPECT_EQ(next, (std::vector<std::string>{"S"}));
  EXPECT_THROW(label_set({"a+b"}), std::invalid_argument);
}

}  // namespace
}  // namespace explica::crf
