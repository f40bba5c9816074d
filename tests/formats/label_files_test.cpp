// Human label files: the documented JSON Lines and CSV forms, round trips, and errors that
// name file:line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/label_files.hpp"

namespace explica::formats {
namespace {

std::vector<PlanLabels> sample_plans() {
  return {
      PlanLabels{"rover-1", {{{"START"}, {"C"}}, {{"C"}, {"S"}}, {{}, {}}, {{"S"}, {}}}},
      PlanLabels{"with,comma \"quoted\"", {{{"START"}, {}}, {{"C", "O"}, {"S"}}}},
      PlanLabels{"empty-plan", {{{"START"}, {}}}},
  };
}

TEST(LabelJsonLines, ReadsTheIssueExampleVerbatim) {
  std::istringstream in(
      R"({"plan_id": "p7", "labels": [{"current": ["START"], "next": ["C"]}, {"current": ["C"], "next": ["S"]}, {"current": [], "next": []}]})"
      "\n");
  const auto plans = read_label_json_lines(in, "x.jsonl");
  ASSERT_EQ(plans.size(), 1u);
  EXPECT_EQ(plans[0].plan_id, "p7");
  ASSERT_EQ(plans[0].labels.size(), 3u);
  EXPECT_EQ(plans[0].labels[0].current, std::vector<std::string>{"START"});
  EXPECT_EQ(plans[0].labels[1].next, std::vector<std::string>{"S"});
  EXPECT_TRUE(plans[0].labels[2].current.empty());
  EXPECT_TRUE(plans[0].labels[2].next.empty());
}

TEST(LabelJsonLines, WritesOneCompactObjectPerLine) {
  EXPECT_EQ(label_json_line(sample_plans()[0]),
            R"({"plan_id":"rover-1","labels":[{"current":["START"],"next":["C"]},{"current":["C"],"next":["S"]},)"
            R"({"current":[],"next":[]},{"current":["S"],"next":[]}]})");
}

TEST(LabelJsonLines, RoundTrips) {
  std::stringstream buffer;
  write_label_json_lines(buffer, sample_plans());
  EXPECT_EQ(read_label_json_lines(buffer, "mem"), sample_plans());
}

TEST(LabelCsv, RoundTripsIncludingQuotedIdsAndMultiLabels) {
  std::stringstream buffer;
  write_label_csv(buffer, sample_plans());
  EXPECT_EQ(read_label_csv(buffer, "mem"), sample_plans());
}

TEST(LabelCsv, OneRowPerStepWithBarJoinedSets) {
  std::ostringstream out;
  write_label_csv(out, {sample_plans()[0], PlanLabels{"m", {{{"START"}, {"C", "O"}}}}});
  EXPECT_EQ(out.str(),
            "plan_id,step,current,next\n"
            "rover-1,0,START,C\nrover-1,1,C,S\nrover-1,2,,\nrover-1,3,S,\n"
            "m,0,START,C|O\n");
}

TEST(LabelCsv, AcceptsCrlfAndBlankLines) {
  std::istringstream in("plan_id,step,current,next\r\np,0,START,C\r\n\r\np,1,C,\r\n");
  const auto plans = read_label_csv(in, "s.csv");
  ASSERT_EQ(plans.size(), 1u);
  EXPECT_EQ(plans[0], (PlanLabels{"p", {{{"START"}, {"C"}}, {{"C"}, {}}}}));
}

std::string error_of(const std::string& text, LabelFileFormat format) {
  std::istringstream in(text);
  try {
    read_labels(in, format, "labels.txt");
  } catch (const LabelFileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LabelFileErrors, NameFileAndLine) {
  const auto jsonl = LabelFileFormat::json_lines;
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":[],\"next\":[]}]}\n{oops\n", jsonl).rfind("labels.txt:2: not JSON", 0), 0u);
  EXPECT_EQ(error_of("\n{\"labels\":[]}\n", jsonl), "labels.txt:2: missing string field 'plan_id'");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":[1],\"next\":[]}]}\n", jsonl),
            "labels.txt:1: labels[0].current holds a non-string task");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":[]}]}\n", jsonl),
            "labels.txt:1: labels[0] needs both 'current' and 'next'");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":[],\"next\":[]}]}\n"
                     "{\"plan_id\":\"a\",\"labels\":[{\"current\":[],\"next\":[]}]}\n", jsonl),
            "labels.txt:2: plan_id 'a' appears twice");
  const auto csv = LabelFileFormat::csv;
  EXPECT_EQ(error_of("plan,step\n", csv), "labels.txt:1: expected the header row plan_id,step,current,next");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,0,START,C\np,2,C,\n", csv),
            "labels.txt:3: step 2 out of order (expected 1)");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,1,START,C\n", csv), "labels.txt:2: a plan's first row must be step 0");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,x,START,C\n", csv), "labels.txt:2: step 'x' is not a number");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,0,START\n", csv), "labels.txt:2: expected 4 fields, found 3");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,0,C||S,\n", csv), "labels.txt:2: empty task name in label 'C||S'");
  EXPECT_EQ(error_of("plan_id,step,current,next\n\"multi\nline\",0,START,\np,0,\"x\n", csv),
            "labels.txt:4: unterminated quoted field");
}

TEST(LabelFiles, FileRoundTripPicksTheFormatFromTheExtension) {
  const auto dir = std::filesystem::temp_directory_path() / ("explica_label_files_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"labels.jsonl", "labels.csv"}) {
    const auto path = dir / name;
    write_label_file(path, sample_plans(), label_file_format_of(path));
    EXPECT_EQ(read_label_file(path), sample_plans()) << name;
  }
  std::ifstream csv(dir / "labels.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "plan_id,step,current,next");
  std::filesystem::remove_all(dir);
}

TEST(LabelFiles, CsvRefusesTaskNamesItCannotRepresent) {
  std::ostringstream out;
  EXPECT_THROW(write_label_csv(out, {PlanLabels{"p", {{{"A|B"}, {}}}}}), std::invalid_argument);
}

}  // namespace
}  // namespace explica::formats
