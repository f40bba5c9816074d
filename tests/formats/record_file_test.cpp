#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "formats/crc32c.hpp"
#include "formats/record_file_stream.hpp"
#include "tests/formats/test_records.hpp"

namespace explica::formats {
namespace {

namespace fs = std::filesystem;

class RecordFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("explica-records-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write_plans(const std::string& name, int count, RecordFileWriterOptions options = {}) {
    const fs::path path = dir_ / name;
    RecordFileSink<Plan> sink(path, R"({"stage":"test"})", options);
    for (int i = 0; i < count; ++i) sink.put(test::sample_plan(i));
    sink.close();
    return path;
  }

  static std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  static void spit(const fs::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }

  // Reads every record; returns how many, or throws what the reader threw.
  static std::uint64_t read_all(const fs::path& path) {
    RecordFileSource<Plan> source(path);
    Plan plan;
    std::uint64_t n = 0;
    while (source.next(plan)) ++n;
    return n;
  }

  fs::path dir_;
};

TEST(Crc32c, KnownVectors) {
  // RFC 3720 B.4 test vectors and the classic check value.
  EXPECT_EQ(crc32c("123456789"), 0xe3069283u);
  const std::string zeros(32, '\0');
  EXPECT_EQ(crc32c(zeros), 0x8a9136aau);
  const std::string ones(32, '\xff');
  EXPECT_EQ(crc32c(ones), 0x62a8ab43u);
  std::string ascending(32, '\0');
  for (int i = 0; i < 32; ++i) ascending[static_cast<std::size_t>(i)] = static_cast<char>(i);
  EXPECT_EQ(crc32c(ascending), 0x46dd794eu);
  // Extending in pieces equals one pass.
  EXPECT_EQ(crc32c_extend(crc32c("1234"), "56789", 5), 0xe3069283u);
}

TEST_F(RecordFileTest, RoundTripsEveryRecordInOrder) {
  const fs::path path = write_plans("plans.rec", 300, {.compression_level = 3, .frame_bytes = 4096});
  RecordFileSource<Plan> source(path);
  EXPECT_EQ(source.header().record_type, "Plan");
  EXPECT_EQ(source.header().parameters, R"({"stage":"test"})");
  Plan plan;
  int i = 0;
  while (source.next(plan)) {
    EXPECT_EQ(encode_record(plan), encode_record(test::sample_plan(i))) << "record " << i;
    ++i;
  }
  EXPECT_EQ(i, 300);
  EXPECT_EQ(source.footer().record_count, 300u);
}

TEST_F(RecordFileTest, EmptyFileIsValid) {
  EXPECT_EQ(read_all(write_plans("empty.rec", 0)), 0u);
}

TEST_F(RecordFileTest, SameRecordsGiveSameBytes) {
  const auto a = slurp(write_plans("a.rec", 200));
  const auto b = slurp(write_plans("b.rec", 200));
  EXPECT_EQ(a, b);
}

TEST_F(RecordFileTest, ContentHashDoesNotDependOnCompression) {
  const fs::path fast = write_plans("fast.rec", 100, {.compression_level = 1, .frame_bytes = 1024});
  const fs::path small = write_plans("small.rec", 100, {.compression_level = 19, .frame_bytes = 1 << 20});
  EXPECT_NE(slurp(fast), slurp(small));
  const auto [h1, f1] = RecordFileReader::read_header_and_footer(fast);
  const auto [h2, f2] = RecordFileReader::read_header_and_footer(small);
  EXPECT_EQ(f1.content_hash, f2.content_hash);
  EXPECT_EQ(f1.record_count, 100u);
}

TEST_F(RecordFileTest, EveryFlippedByteIsDetected) {
  const fs::path good = write_plans("good.rec", 12, {.compression_level = 3, .frame_bytes = 600});
  const std::string bytes = slurp(good);
  ASSERT_GT(bytes.size(), 500u);
  const fs::path bad = dir_ / "bad.rec";
  for (std::size_t offset = 0; offset < bytes.size(); ++offset) {
    for (unsigned char mask : {0x01, 0x10, 0xff}) {
      std::string corrupt = bytes;
      corrupt[offset] = static_cast<char>(corrupt[offset] ^ mask);
      spit(bad, corrupt);
      EXPECT_THROW(read_all(bad), RecordFileError) << "flip 0x" << std::hex << int(mask) << " at byte " << std::dec
                                                   << offset << " went unnoticed";
    }
  }
}

TEST_F(RecordFileTest, EveryTruncationIsDetected) {
  const fs::path good = write_plans("good.rec", 12, {.compression_level = 3, .frame_bytes = 600});
  const std::string bytes = slurp(good);
  const fs::path bad = dir_ / "cut.rec";
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    spit(bad, bytes.substr(0, length));
    EXPECT_THROW(read_all(bad), RecordFileError) << "truncation to " << length << " bytes went unnoticed";
  }
}

TEST_F(RecordFileTest, AppendedGarbageIsDetected) {
  const std::string bytes = slurp(write_plans("good.rec", 3));
  const fs::path bad = dir_ / "long.rec";
  spit(bad, bytes + "x");
  EXPECT_THROW(read_all(bad), RecordFileError);
}

TEST_F(RecordFileTest, ErrorNamesFileAndRecord) {
  const std::string bytes = slurp(write_plans("good.rec", 50, {.compression_level = 0, .frame_bytes = 1 << 20}));
  // Level 0 still compresses; corrupt the middle of the data frame and expect a record-level message.
  std::string corrupt = bytes;
  corrupt[bytes.size() / 2] = static_cast<char>(corrupt[bytes.size() / 2] ^ 0x40);
  const fs::path bad = dir_ / "middle.rec";
  spit(bad, corrupt);
  try {
    read_all(bad);
    FAIL() << "corruption not detected";
  } catch (const RecordFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(bad.string()), std::string::npos) << what;
    EXPECT_NE(what.find("byte "), std::string::npos) << what;
  }
}

TEST_F(RecordFileTest, WrongRecordTypeIsRefused) {
  const fs::path path = write_plans("plans.rec", 2);
  try {
    RecordFileSource<Problem> source(path);
    FAIL();
  } catch (const RecordFileError& e) {
    EXPECT_NE(std::string(e.what()).find("holds Plan records, expected Problem"), std::string::npos) << e.what();
  }
}

struct PlanVersion2 : Plan {
  static constexpr std::uint32_t schema_version = 2;
};

TEST_F(RecordFileTest, UnknownSchemaVersionIsRefused) {
  const fs::path path = dir_ / "v2.rec";
  {
    RecordFileSink<PlanVersion2> sink(path, "{}");
    sink.put(PlanVersion2{});
    sink.close();
  }
  try {
    RecordFileSource<Plan> source(path);
    FAIL();
  } catch (const RecordFileError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown schema version 2"), std::string::npos) << e.what();
  }
}

TEST_F(RecordFileTest, MissingEndMarkerIsNamed) {
  const std::string bytes = slurp(write_plans("good.rec", 5));
  const fs::path bad = dir_ / "noend.rec";
  // The end marker is the last 108 bytes.
  spit(bad, bytes.substr(0, bytes.size() - 108));
  try {
    read_all(bad);
    FAIL();
  } catch (const RecordFileError& e) {
    EXPECT_NE(std::string(e.what()).find("after frame 0: missing end marker (records >= 5 lost"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RecordFileReader::read_header_and_footer(bad), RecordFileError);
}

TEST_F(RecordFileTest, AbandonedWriterLeavesNothing) {
  const fs::path path = dir_ / "abandoned.rec";
  {
    RecordFileSink<Plan> sink(path, "{}");
    sink.put(test::sample_plan(0));
    // destroyed without close(), as when a stage throws
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(RecordFileTest, KilledWriterLeavesNoValidFile) {
  const fs::path path = dir_ / "killed.rec";
  const std::string previous = slurp(write_plans("killed.rec", 3));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RecordFileSink<Plan> sink(path, "{}", {.compression_level = 1, .frame_bytes = 512});
    for (int i = 0; i < 500; ++i) sink.put(test::sample_plan(i));
    ::_exit(0);  // dies mid-stream: no close(), no destructors
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  // The target still holds the earlier complete file; the interrupted one is a temporary without end marker.
  EXPECT_EQ(slurp(path), previous);
  int temporaries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    if (entry.path() == path) continue;
    ++temporaries;
    EXPECT_NE(entry.path().filename().string().find(".tmp-"), std::string::npos);
    EXPECT_THROW(read_all(entry.path()), RecordFileError);
  }
  EXPECT_EQ(temporaries, 1);
}

TEST_F(RecordFileTest, ManyRecordsStreamThroughBoundedFrames) {
  // 20,000 records in 64 KiB frames: the reader never holds more than one frame's records.
  const fs::path path = write_plans("many.rec", 20000, {.compression_level = 1, .frame_bytes = 64 * 1024});
  EXPECT_EQ(read_all(path), 20000u);
}

}  // namespace
}  // namespace explica::formats
