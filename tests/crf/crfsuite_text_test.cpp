// CRFsuite's text format: labels, attributes with and without values, escaping, blank lines.
#include <gtest/gtest.h>

#include <sstream>

#include "crf/crfsuite_text.hpp"

namespace explica::crf {
namespace {

std::vector<std::vector<TextItem>> parse(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::vector<TextItem>> out;
  read_crfsuite_text(in, "test", [&](const std::vector<TextItem>& s) { out.push_back(s); });
  return out;
}

TEST(CrfsuiteText, ReadsSequencesItemsAndValues) {
  const auto s = parse("B-NP\tw=He\tpos=PRP:0.5\n"
                       "B-VP\tw=reckons\n"
                       "\n\n"
                       "O\tw=.\t\t__EOS__\r\n");
  ASSERT_EQ(s.size(), 2u);
  ASSERT_EQ(s[0].size(), 2u);
  EXPECT_EQ(s[0][0].label, "B-NP");
  EXPECT_EQ(s[0][0].names, (std::vector<std::string>{"w=He", "pos=PRP"}));
  EXPECT_EQ(s[0][0].values, (std::vector<double>{1.0, 0.5}));
  EXPECT_EQ(s[1][0].names, (std::vector<std::string>{"w=.", "__EOS__"}));
}

TEST(CrfsuiteText, UnescapesColonsAndBackslashes) {
  const auto s = parse("L\tw=a\\:b:2\tx\\\\y\tt=12\\:30\n");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0][0].names, (std::vector<std::string>{"w=a:b", "x\\y", "t=12:30"}));
  EXPECT_EQ(s[0][0].values, (std::vector<double>{2.0, 1.0, 1.0}));
  const std::string line = format_crfsuite_item("L", {{"w=a:b", 2.0}, {"x\\y", 1.0}});
  EXPECT_EQ(parse(line + "\n")[0][0].names, (std::vector<std::string>{"w=a:b", "x\\y"}));
}

TEST(CrfsuiteText, EmptyLabelIsAllowedForTagging) {
  const auto s = parse("\tw=x\n");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0][0].label, "");
  EXPECT_EQ(s[0][0].names.size(), 1u);
}

TEST(CrfsuiteText, BadValueNamesTheLine) {
  try {
    parse("A\tx\n\nB\ty:abc\n");
    FAIL() << "expected a DataFormatError";
  } catch (const DataFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("test:3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace explica::crf
