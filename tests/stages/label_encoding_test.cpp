#include <gtest/gtest.h>

#include "stages/label_encoding.hpp"

namespace explica::stages {
namespace {

TEST(LabelEncoding, PairLabelsRoundTrip) {
  const formats::StepLabel start{{"START"}, {"COLLECT"}};
  EXPECT_EQ(encode_step_label(start, LabelScheme::Pair), "START>COLLECT");
  const formats::StepLabel empty{};
  EXPECT_EQ(encode_step_label(empty, LabelScheme::Pair), "->-");
  const auto back = decode_step_label("START>COLLECT", LabelScheme::Pair);
  EXPECT_EQ(back.current, start.current);
  EXPECT_EQ(back.next, start.next);
  EXPECT_TRUE(decode_step_label("->-", LabelScheme::Pair).current.empty());
}

TEST(LabelEncoding, SetsAreCanonicalWhateverTheirOrder) {
  // The paper's L = 2^T: a label is a set, so {S, C} and {C, S, C} are one CRF label.
  EXPECT_EQ(encode_label_set({"STORE", "COLLECT"}), "COLLECT+STORE");
  EXPECT_EQ(encode_label_set({"COLLECT", "STORE", "COLLECT"}), "COLLECT+STORE");
  EXPECT_EQ(decode_label_set("COLLECT+STORE"), (std::vector<std::string>{"COLLECT", "STORE"}));
  EXPECT_EQ(encode_step_label({{"B"}, {"A"}}, LabelScheme::Current), "B");
}

TEST(LabelEncoding, RefusesTaskNamesThatWouldNotRoundTrip) {
  EXPECT_THROW(encode_label_set({"A+B"}), std::invalid_argument);
  EXPECT_THROW(encode_label_set({"-"}), std::invalid_argument);
  EXPECT_THROW(decode_step_label("AB", LabelScheme::Pair), std::invalid_argument);
  EXPECT_THROW(parse_label_scheme("pairs"), std::invalid_argument);
}

}  // namespace
}  // namespace explica::stages
