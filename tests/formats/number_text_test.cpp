// Numbers as text (formats/number_text.hpp), the one rule of the parameter checker and of the
// dds:// options: whole texts only, no wrap, no truncation, no leading space, no hex.
#include <gtest/gtest.h>

#include <cmath>

#include "formats/number_text.hpp"

namespace explica::formats {
namespace {

TEST(NumberText, IntegersAreWholeDecimalTextsInRange) {
  EXPECT_EQ(unsigned_from_text("0"), 0u);
  EXPECT_EQ(unsigned_from_text("18446744073709551615"), UINT64_MAX);
  EXPECT_EQ(std::get<std::int64_t>(*integer_from_text("-9223372036854775808")), INT64_MIN);
  for (const char* bad : {"", "-1", "1.5", "2.0", " 1", "1 ", "+1", "0x10", "1e3", "18446744073709551616", "one"})
    EXPECT_FALSE(unsigned_from_text(bad)) << bad;
  EXPECT_FALSE(integer_from_text("-9223372036854775809"));
  EXPECT_FALSE(integer_from_text("--1"));
}

TEST(NumberText, RealsAreWholeTexts) {
  EXPECT_EQ(real_from_text("0.5"), 0.5);
  EXPECT_EQ(real_from_text("1e-5"), 1e-5);
  EXPECT_EQ(real_from_text("-2"), -2.0);
  for (const char* bad : {"", " 1", "1 ", "1,5", "0x1p3", "1.5s", "."}) EXPECT_FALSE(real_from_text(bad)) << bad;
  // inf and nan are read; every caller's range check refuses them.
  EXPECT_TRUE(std::isinf(*real_from_text("inf")));
  EXPECT_TRUE(std::isnan(*real_from_text("nan")));
}

}  // namespace
}  // namespace explica::formats
