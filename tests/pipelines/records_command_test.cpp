#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/json_view.hpp"
#include "formats/record_file_stream.hpp"
#include "tests/formats/test_records.hpp"
#include "tests/pipelines/command_runner.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

class RecordsCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("explica-records-cmd-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    file_ = dir_ / "labeled.rec";
    formats::RecordFileSink<formats::LabeledPlan> sink(file_, R"({"stage":"label"})",
                                                       {.compression_level = 3, .frame_bytes = 400});
    for (int i = 0; i < 3; ++i) sink.put(test::sample_labeled_plan(i));
    sink.close();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, file_;
};

TEST_F(RecordsCommand, CatPrintsOneJsonLinePerRecord) {
  const auto r = test::run_explica("records cat " + file_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream lines(r.output);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = formats::Json::parse(line);
    EXPECT_EQ(j["plan"]["plan_id"], "plan-" + std::to_string(n));
    EXPECT_EQ(j["labels"][0]["current"][0], "START");
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST_F(RecordsCommand, StatReportsTypeCountAndHash) {
  const auto r = test::run_explica("records stat --json " + file_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = formats::Json::parse(r.output);
  EXPECT_EQ(j["record_type"], "LabeledPlan");
  EXPECT_EQ(j["record_count"], 3);
  EXPECT_EQ(j["content_hash"].get<std::string>().size(), 32u);
  EXPECT_EQ(j["parameters"]["stage"], "label");
}

TEST_F(RecordsCommand, VerifyFailsOnEveryCorruptedCopy) {
  ASSERT_EQ(test::run_explica("records verify " + file_.string()).exit_code, 0);
  std::ifstream in(file_, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  // A process per copy is slow, so the command is run on every byte of the header and end marker
  // and every 5th byte between; RecordFileTest.EveryFlippedByteIsDetected covers every byte in-process.
  const std::size_t stride = std::getenv("EXPLICA_SANITIZE_BUILD") ? 13 : 5;
  const fs::path bad = dir_ / "bad.rec";
  for (std::size_t offset = 0; offset < bytes.size(); offset += (offset < 96 || offset + 120 > bytes.size()) ? 1 : stride) {
    std::string corrupt = bytes;
    corrupt[offset] = static_cast<char>(corrupt[offset] ^ 0x5a);
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(corrupt.data(), static_cast<std::streamsize>(corrupt.size()));
    const auto r = test::run_explica("records verify " + bad.string());
    EXPECT_EQ(r.exit_code, 2) << "byte " << offset << ": " << r.output;
    EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
  }
  for (std::size_t length : {std::size_t{0}, std::size_t{7}, bytes.size() / 2, bytes.size() - 1}) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(length));
    EXPECT_EQ(test::run_explica("records verify " + bad.string()).exit_code, 2) << "truncated to " << length;
  }
}

TEST_F(RecordsCommand, MissingFileAndBadUsageExitTwo) {
  EXPECT_EQ(test::run_explica("records verify " + (dir_ / "absent.rec").string()).exit_code, 2);
  EXPECT_EQ(test::run_explica("records cat").exit_code, 2);
  EXPECT_EQ(test::run_explica("records frobnicate x").exit_code, 2);
  EXPECT_EQ(test::run_explica("records --help").exit_code, 0);
}

}  // namespace
}  // namespace explica
