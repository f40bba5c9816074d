// Human label files: the documented JSON Lines and CSV forms, round trips, and errors that
// name file:line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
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
  EXPECT_EQ(error_of("\n{\"labels\":[]}\n", jsonl), "labels.txt:2: missing field 'plan_id'");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":[1],\"next\":[]}]}\n", jsonl),
            "labels.txt:1: labels[0].current[0] must be a task name (a string), found number");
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
  EXPECT_EQ(error_of("plan_id,step,current,next\np,x,START,C\n", csv), "labels.txt:2: step 'x' is not a whole number >= 0");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,0,START\n", csv), "labels.txt:2: expected 4 fields, found 3");
  EXPECT_EQ(error_of("plan_id,step,current,next\np,0,C||S,\n", csv), "labels.txt:2: empty task name in current label 'C||S'");
  EXPECT_EQ(error_of("plan_id,step,current,next\n\"multi\nline\",0,START,\np,0,\"x\n", csv),
            "labels.txt:4: unterminated quoted field");
}

TEST(LabelFileErrors, WrongTypesAreNamed) {
  const auto jsonl = LabelFileFormat::json_lines;
  EXPECT_EQ(error_of("{\"plan_id\":5,\"labels\":[]}\n", jsonl), "labels.txt:1: field 'plan_id' must be a string, found number");
  EXPECT_EQ(error_of("{\"plan_id\":\"\",\"labels\":[]}\n", jsonl), "labels.txt:1: field 'plan_id' is empty");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":{}}\n", jsonl), "labels.txt:1: field 'labels' must be a list, found object");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":\"C\",\"next\":[]}]}\n", jsonl),
            "labels.txt:1: labels[0].current must be a list of task names, found string");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[7]}\n", jsonl),
            "labels.txt:1: labels[0] must be an object {current, next}, found number");
  EXPECT_EQ(error_of("[1,2]\n", jsonl), "labels.txt:1: expected one JSON object per line, found array");
  EXPECT_EQ(error_of("{\"plan_id\":\"a\",\"labels\":[{\"current\":[\"\"],\"next\":[]}]}\n", jsonl),
            "labels.txt:1: labels[0].current[0] holds an empty task name");
  const auto csv = LabelFileFormat::csv;
  EXPECT_EQ(error_of("plan_id,step,current,next\np,-1,START,C\n", csv), "labels.txt:2: step '-1' is not a whole number >= 0");
  EXPECT_EQ(error_of("plan_id,step,current,next\n,0,START,C\n", csv), "labels.txt:2: plan_id is empty");
}

TEST(LabelFileErrors, DeepNestingIsRefusedBeforeParsing) {
  // 100,000 levels: nlohmann would build (and later destroy) all of them; the reader refuses at
  // level 65 and names the line and column.
  std::string line = "{\"plan_id\":\"a\",\"labels\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  const std::string what = error_of("\n" + line + "\n", LabelFileFormat::json_lines);
  EXPECT_EQ(what, "labels.txt:2: JSON nested deeper than 64 levels (at column 88)");
  // Brackets inside strings do not count.
  std::istringstream fine("{\"plan_id\":\"" + std::string(1000, '[') + "\",\"labels\":[{\"current\":[],\"next\":[]}]}\n");
  EXPECT_EQ(read_label_json_lines(fine, "x").size(), 1u);
}

TEST(LabelFileErrors, OverlongLinesAreRefused) {
  const std::string huge(17u << 20, 'x');
  EXPECT_EQ(error_of("\n" + huge + "\n", LabelFileFormat::json_lines), "labels.txt:2: line longer than 16 MiB");
  EXPECT_EQ(error_of("plan_id,step,current,next\n" + huge + "\n", LabelFileFormat::csv),
            "labels.txt:2: row longer than 16 MiB");
}

TEST(LabelFileErrors, TasksOutsideTheDomainAreRefused) {
  const std::set<std::string> tasks{"C", "S"};
  std::istringstream good("{\"plan_id\":\"a\",\"labels\":[{\"current\":[\"START\"],\"next\":[\"C\"]},"
                          "{\"current\":[\"C\"],\"next\":[\"S\"]}]}\n");
  EXPECT_EQ(read_label_json_lines(good, "x", &tasks).size(), 1u);
  try {
    std::istringstream bad("{\"plan_id\":\"a\",\"labels\":[{\"current\":[\"START\"],\"next\":[\"Q\"]}]}\n");
    read_label_json_lines(bad, "x.jsonl", &tasks);
    FAIL();
  } catch (const LabelFileError& e) {
    EXPECT_EQ(std::string(e.what()), "x.jsonl:1: labels[0].next[0]: task 'Q' is not one of the domain's tasks (C, S)");
  }
  std::istringstream csv("plan_id,step,current,next\np,0,START,C\np,1,START,S\n");
  EXPECT_THROW(read_label_csv(csv, "x.csv", &tasks), LabelFileError);  // START only for a_0
}

TEST(LabelFiles, WriterRefusesAMissingFolder) {
  const auto missing = std::filesystem::temp_directory_path() / ("explica_no_folder_" + std::to_string(::getpid()));
  std::filesystem::remove_all(missing);
  try {
    write_label_file(missing / "labels.jsonl", sample_plans(), LabelFileFormat::json_lines);
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()), (missing / "labels.jsonl").string() + ": folder " + missing.string() + " does not exist");
  }
  EXPECT_FALSE(std::filesystem::exists(missing));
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

// Multi-label actions (L = 2^T): a set survives JSON -> CSV -> JSON unchanged, in both fields.
TEST(LabelSets, SetsConvertBetweenTheFormatsUnchanged) {
  const std::vector<PlanLabels> plans{
      PlanLabels{"m1", {{{"START"}, {"COLLECT", "OBSERVE"}}, {{"COLLECT", "OBSERVE"}, {"STORE"}}, {{"OBSERVE"}, {}}}}};
  std::stringstream json;
  write_label_json_lines(json, plans);
  EXPECT_NE(json.str().find(R"("current":["COLLECT","OBSERVE"])"), std::string::npos) << json.str();
  const auto from_json = read_label_json_lines(json, "m.jsonl");
  std::stringstream csv;
  write_label_csv(csv, from_json);
  EXPECT_NE(csv.str().find("m1,1,COLLECT|OBSERVE,STORE\n"), std::string::npos) << csv.str();
  EXPECT_EQ(read_label_csv(csv, "m.csv"), plans);
}

TEST(LabelSets, ATaskTwiceInOneLabelIsKeptAsWrittenAndCountsOnce) {
  const std::string csv = "plan_id,step,current,next\np,0,START,\np,1,C|O|C,\n";
  std::istringstream in(csv);
  const auto plans = read_label_csv(in, "labels.csv");
  ASSERT_EQ(plans.size(), 1u);
  EXPECT_EQ(plans[0].labels[1].current, (std::vector<std::string>{"C", "O", "C"}));
  std::ostringstream out;
  write_label_csv(out, plans);
  EXPECT_EQ(out.str(), csv);
}

TEST(LabelSets, NamesTheCrfEncodingReservesAreRefused) {
  for (const std::string task : {"C+O", "C>O", "-", "A|B"}) {
    const std::string json = R"({"plan_id": "p", "labels": [{"current": ["START"], "next": [")" + task + R"("]}]})";
    const std::string error = error_of(json, LabelFileFormat::json_lines);
    EXPECT_NE(error.find("labels.txt:1: labels[0].next[0]: task name '" + task + "'"), std::string::npos) << error;
    EXPECT_NE(error.find("reserved"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace explica::formats

namespace explica::formats {
namespace {

// Issue 24: ill-formed UTF-8 is named by the field (JSON Lines) or column (CSV) that holds it,
// instead of a parser message quoting the bad byte; a number where a task name is meant is
// refused, not converted.
TEST(LabelFileErrors, IllFormedUtf8NamesTheFieldThatHoldsIt) {
  auto error_in = [](const std::string& text, LabelFileFormat format) {
    std::istringstream in(text);
    try {
      read_labels(in, format, "labels.txt");
    } catch (const LabelFileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_in("{\"plan_id\":\"a\",\"labels\":[{\"current\":[\"START\"],\"next\":[\"C\xff\"]}]}\n",
                     LabelFileFormat::json_lines),
            "labels.txt:1: field 'labels[0].next[0]': not valid UTF-8 (byte 56 is 0xFF)");
  EXPECT_EQ(error_in("{\"plan_id\":\"a\xed\xa0\x80\",\"labels\":[]}\n", LabelFileFormat::json_lines),
            "labels.txt:1: field 'plan_id': not valid UTF-8 (byte 13 is 0xED)");  // an encoded surrogate
  EXPECT_EQ(error_in("plan_id,step,current,next\np,0,START,C\xfe\n", LabelFileFormat::csv),
            "labels.txt:2: column next: not valid UTF-8 (byte 1 of the field)");
  EXPECT_EQ(error_in("{\"plan_id\":\"a\",\"labels\":[{\"current\":[\"START\"],\"next\":[2.0]}]}\n",
                     LabelFileFormat::json_lines),
            "labels.txt:1: labels[0].next[0] must be a task name (a string), found number");
}

}  // namespace
}  // namespace explica::formats
