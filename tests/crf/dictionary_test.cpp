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

}  // namespace
}  // namespace explica::crf
