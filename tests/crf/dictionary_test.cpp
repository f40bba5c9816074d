#include <gtest/gtest.h>

#include "crf/dictionary.hpp"

namespace explica::crf {
namespace {

TEST(Dictionary, IdsFollowFirstInsertionAndSurviveGrowth) {
  Dictionary d;
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(d.intern("name" + std::to_string(i)), static_cast<std::uint32_t>(i));
  EXPECT_EQ(d.intern("name17"), 17u);
  EXPECT_EQ(d.size(), 1000u);
  EXPECT_EQ(d.find("name999"), 999u);
  EXPECT_FALSE(d.find("name1000").has_value());
  EXPECT_FALSE(Dictionary{}.find("x").has_value());
  const Dictionary copy = Dictionary::from_names(d.names());
  for (int i = 0; i < 1000; i += 37) EXPECT_EQ(copy.find("name" + std::to_string(i)), static_cast<std::uint32_t>(i));
  EXPECT_THROW(Dictionary::from_names({"a", "b", "a"}), std::invalid_argument);
}

TEST(Dictionary, BatchLookupAgreesWithFindAndNamesNeedNotBeShort) {
  Dictionary d;
  std::vector<std::string> names;
  for (int i = 0; i < 300; ++i) names.push_back(std::string(static_cast<std::size_t>(i % 40), 'x') + std::to_string(i));
  for (const auto& n : names) d.intern(n);
  std::vector<std::string_view> queries;
  for (const auto& n : names) queries.emplace_back(n);
  queries.emplace_back("never added");
  queries.emplace_back("");
  std::vector<std::uint32_t> ids(queries.size());
  d.find_all(queries, ids);
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(ids[i], i);
  EXPECT_EQ(ids[300], Dictionary::kUnknown);
  EXPECT_EQ(ids[301], Dictionary::kUnknown);
  EXPECT_EQ(d.name(123), names[123]);
}

TEST(Dictionary, PackedFormRoundTripsAndIsChecked) {
  Dictionary d;
  for (const char* n : {"alpha", "", "gamma|delta", "alpha2"}) d.intern(n);
  const Dictionary copy = Dictionary::from_packed(d.packed_names(), d.name_ends());
  EXPECT_EQ(copy.names(), d.names());
  EXPECT_EQ(copy.find(""), 1u);
  EXPECT_THROW(Dictionary::from_packed("abab", {2, 4}), std::invalid_argument);     // "ab" twice
  EXPECT_THROW(Dictionary::from_packed("abc", {2, 1}), std::invalid_argument);      // not ascending
  EXPECT_THROW(Dictionary::from_packed("abc", {1, 2}), std::invalid_argument);      // does not span
}

}  // namespace
}  // namespace explica::crf
