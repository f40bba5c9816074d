// CRFsuite's text format: labels, attributes with and without values, escaping, blank lines.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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

std::string error_of(const std::string& text, CrfsuiteTextRules rules = {}) {
  try {
    std::istringstream in(text);
    read_crfsuite_text(in, "data.txt", [](const std::vector<TextItem>&) {}, rules);
  } catch (const DataFormatError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(CrfsuiteText, WhitespaceOnlyLinesAreRefusedWithTheLine) {
  EXPECT_EQ(error_of("A\tx\n\t\t\nB\ty\n"),
            "data.txt:2: the line holds only spaces or tabs (a line between sequences must be empty; an item line "
            "starts with its label)");
  EXPECT_EQ(error_of("A\tx\n \nB\ty\n").rfind("data.txt:2: the line holds only spaces or tabs", 0), 0u);
  EXPECT_EQ(error_of("A\tx\n\t\r\n").rfind("data.txt:2: ", 0), 0u);
}

TEST(CrfsuiteText, BadAttributesAreRefusedWithTheLine) {
  EXPECT_EQ(error_of("A\t:2\n"), "data.txt:1: attribute field ':2' has an empty name");
  EXPECT_EQ(error_of("A\tx:nan\n"), "data.txt:1: attribute 'x' has the value 'nan': values must be finite numbers");
  EXPECT_EQ(error_of("A\tx:inf\n"), "data.txt:1: attribute 'x' has the value 'inf': values must be finite numbers");
  EXPECT_EQ(error_of("A\tx:-infinity\n").rfind("data.txt:1: attribute 'x' has the value", 0), 0u);
  EXPECT_EQ(error_of("A\tx:1e999\n").rfind("data.txt:1: attribute 'x' has a value that is not a number", 0), 0u);
  EXPECT_EQ(error_of("A\tx:\n"), "data.txt:1: attribute 'x' has a value that is not a number: ''");
  EXPECT_EQ(error_of("A\tx:1.5abc\n"), "data.txt:1: attribute 'x' has a value that is not a number: '1.5abc'");
}

TEST(CrfsuiteText, TrainingNeedsLabelsAndSequences) {
  const CrfsuiteTextRules training{.labels_required = true};
  EXPECT_EQ(error_of("A\tx\n\ty\n", training),
            "data.txt:2: the item has an empty label (training data needs a label before the first tab)");
  EXPECT_EQ(error_of("A\tx\n\ty\n"), "accepted");  // tagging: the label column may be empty
  const auto path = std::filesystem::temp_directory_path() / ("explica_empty_" + std::to_string(::getpid()) + ".txt");
  { std::ofstream out(path); out << "\n\n"; }
  DatasetBuilder builder;
  try {
    add_crfsuite_file(builder, path);
    FAIL() << "a file without sequences was accepted for training";
  } catch (const DataFormatError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": holds no sequences", 0), 0u) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(CrfsuiteText, OverlongLinesAreRefused) {
  EXPECT_EQ(error_of("A\tx\nB\t" + std::string(5u << 20, 'y') + "\n"), "data.txt:2: line longer than 4 MiB");
}

}  // namespace
}  // namespace explica::crf

namespace explica::crf {
namespace {

// The data set's very first attribute may carry a weight: it must be kept (it used to be read
// as 1, since values were materialised only when the list was already non-empty).
TEST(DatasetBuilder, KeepsTheWeightOfTheVeryFirstAttribute) {
  DatasetBuilder builder;
  const std::vector<NamedAttribute> first{{"a", 2.5}, {"b", 1.0}}, second{{"c", 1.0}, {"d", 0.5}};
  builder.add_item(first, "X");
  builder.add_item(second, "Y");
  builder.end_sequence("s", "");
  const Dataset data = builder.finish();
  ASSERT_FALSE(data.binary());
  const auto first_item = data.item_attributes(0), second_item = data.item_attributes(1);
  ASSERT_EQ(first_item.size(), 2u);
  ASSERT_EQ(second_item.size(), 2u);
  EXPECT_EQ(first_item[0].value, 2.5);
  EXPECT_EQ(first_item[1].value, 1.0);
  EXPECT_EQ(second_item[0].value, 1.0);
  EXPECT_EQ(second_item[1].value, 0.5);
}

}  // namespace
}  // namespace explica::crf
