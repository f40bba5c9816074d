// Damaged record files: every error names the damaged frame (its index, the file byte where it
// starts, its first record), a cut file says where it ends and which records are lost, and no
// length field read from the file drives an allocation.  The expected places come from an
// independent walk of the file's zstd frames (zstd's own frame-size function), not from the reader.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zstd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "formats/binary_codec.hpp"
#include "formats/crc32c.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_stream.hpp"
#include "tests/formats/record_files_fixture.hpp"
#include "tests/formats/test_records.hpp"

namespace explica::formats {
namespace {

namespace fs = std::filesystem;

using testing::slurp;
using testing::spit;

std::uint32_t u32_at(const std::string& bytes, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

void put_u32(std::string& out, std::uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out.append(b, 4);
}

// The file's parts as zstd sees them.
struct Layout {
  struct Frame {
    std::size_t begin = 0, end = 0;
    std::uint64_t first_record = 0, records = 0;
  };
  std::size_t header_end = 0;
  std::vector<Frame> frames;
  std::size_t footer_begin = 0;
  std::uint64_t records = 0;
};

Layout layout_of(const std::string& bytes) {
  Layout layout;
  layout.header_end = 8 + u32_at(bytes, 4);
  std::size_t at = layout.header_end;
  while (u32_at(bytes, at) == 0xFD2FB528u) {
    const std::size_t size = ZSTD_findFrameCompressedSize(bytes.data() + at, bytes.size() - at);
    EXPECT_FALSE(ZSTD_isError(size));
    std::string content(ZSTD_getFrameContentSize(bytes.data() + at, size), '\0');
    EXPECT_EQ(ZSTD_decompress(content.data(), content.size(), bytes.data() + at, size), content.size());
    Layout::Frame frame{at, at + size, layout.records, 0};
    for (std::size_t p = 0; p < content.size(); p += 12 + u32_at(content, p)) ++frame.records;
    layout.records += frame.records;
    layout.frames.push_back(frame);
    at += size;
  }
  layout.footer_begin = at;
  return layout;
}

class RecordFileDamageTest : public testing::RecordFilesFixture {
 protected:
  RecordFileDamageTest() : RecordFilesFixture("explica-damage") {}

  // The reader's complaint about the file, or "" when it reads.
  static std::string error_of(const fs::path& path, RecordFileError* error = nullptr) {
    try {
      RecordFileSource<Plan> source(path);
      Plan plan;
      while (source.next(plan)) {
      }
      return "";
    } catch (const RecordFileError& e) {
      if (error) *error = e;
      return e.what();
    }
  }

};

TEST_F(RecordFileDamageTest, FlippedByteNamesTheFrameThatHoldsIt) {
  const fs::path good = write_plans("good.rec", 40, {.compression_level = 3, .frame_bytes = 700});
  const std::string bytes = slurp(good);
  const Layout layout = layout_of(bytes);
  ASSERT_GE(layout.frames.size(), 10u);
  ASSERT_EQ(layout.records, 40u);
  const fs::path bad = dir_ / "bad.rec";
  int in_frames = 0, hash_only = 0;
  // Every byte of the header and the first frames, every third byte after (the machine is shared).
  for (std::size_t offset = 0; offset < bytes.size(); offset += offset < 1500 ? 1 : 3) {
    std::string corrupt = bytes;
    corrupt[offset] = static_cast<char>(corrupt[offset] ^ 0x10);
    spit(bad, corrupt);
    RecordFileError error("", -1, 0, "");
    const std::string what = error_of(bad, &error);
    ASSERT_FALSE(what.empty()) << "flip at byte " << offset << " went unnoticed";
    EXPECT_EQ(what.rfind(bad.string() + ": ", 0), 0u) << what;
    if (what.find("file hash mismatch") != std::string::npos) {
      // A bit that changes neither zstd's output nor its checks (slack in an entropy-coded
      // block): only the hash over the whole file sees it, and it cannot say where.
      EXPECT_TRUE(offset >= layout.header_end && offset < layout.footer_begin) << what;
      EXPECT_NE(what.find("file bytes 0 to " + std::to_string(layout.footer_begin)), std::string::npos) << what;
      ++hash_only;
      continue;
    }
    EXPECT_LE(error.file_offset(), offset) << what;
    if (offset < layout.header_end) {
      // A flipped size field may make the header reach past the end of the file.
      EXPECT_TRUE(what.find("file byte 0: ") != std::string::npos || what.find("inside the header frame") != std::string::npos)
          << what;
    } else if (offset >= layout.footer_begin) {
      EXPECT_EQ(error.file_offset(), layout.footer_begin) << what;
    } else {
      std::size_t k = 0;
      while (layout.frames[k].end <= offset) ++k;
      const auto& frame = layout.frames[k];
      const std::string where = "frame " + std::to_string(k) + " at file byte " + std::to_string(frame.begin) +
                                " (first record " + std::to_string(frame.first_record) + ")";
      // A flip that hides the frame's end (a cleared last-block bit) reads as the file ending inside it.
      const std::string runs_off = "inside frame " + std::to_string(k) + " (which starts at file byte " +
                                   std::to_string(frame.begin) + "; records >= " +
                                   std::to_string(frame.first_record) + " lost)";
      EXPECT_TRUE(what.find(where) != std::string::npos || what.find(runs_off) != std::string::npos)
          << "flip at byte " << offset << ": " << what;
      EXPECT_EQ(error.frame_index(), static_cast<std::int64_t>(k)) << what;
      EXPECT_EQ(error.file_offset(), frame.begin) << what;
      EXPECT_GE(error.record_index(), static_cast<std::int64_t>(frame.first_record)) << what;
      EXPECT_LT(error.record_index(), static_cast<std::int64_t>(frame.first_record + frame.records)) << what;
      ++in_frames;
    }
  }
  EXPECT_GT(in_frames, 1000);
  EXPECT_LT(hash_only, in_frames / 50) << "more than 2% of flips were placed only by the file hash";
}

TEST_F(RecordFileDamageTest, CutFileSaysWhereItEndsAndWhichRecordsAreLost) {
  const fs::path good = write_plans("good.rec", 30, {.compression_level = 3, .frame_bytes = 700});
  const std::string bytes = slurp(good);
  const Layout layout = layout_of(bytes);
  ASSERT_GE(layout.frames.size(), 8u);
  const fs::path cut = dir_ / "cut.rec";
  // Every length near a part's boundary, every fourth elsewhere (the machine is shared).
  std::set<std::size_t> lengths;
  for (std::size_t length = 0; length < bytes.size(); length += 4) lengths.insert(length);
  std::vector<std::size_t> boundaries{0, layout.header_end, layout.footer_begin, bytes.size()};
  for (const auto& frame : layout.frames) boundaries.push_back(frame.begin);
  for (const std::size_t b : boundaries)
    for (std::size_t d = 0; d < 6; ++d) {
      if (b + d < bytes.size()) lengths.insert(b + d);
      if (b >= d + 1) lengths.insert(b - d - 1);
    }
  for (const std::size_t length : lengths) {
    spit(cut, bytes.substr(0, length));
    const std::string what = error_of(cut);
    ASSERT_FALSE(what.empty()) << "cut to " << length << " bytes went unnoticed";
    const std::string ends = "file ends at byte " + std::to_string(length);
    if (length == 0) {
      EXPECT_NE(what.find("empty file"), std::string::npos) << what;
    } else if (length < layout.header_end) {
      EXPECT_NE(what.find(ends + " inside the header frame"), std::string::npos) << what;
    } else if (length >= layout.footer_begin) {
      if (length == layout.footer_begin) {
        EXPECT_NE(what.find(ends + " after frame " + std::to_string(layout.frames.size() - 1) +
                            ": missing end marker (records >= 30 lost"),
                  std::string::npos)
            << what;
      } else {
        EXPECT_NE(what.find(ends + " inside the end marker"), std::string::npos) << what;
      }
    } else {
      std::size_t k = 0;
      while (layout.frames[k].end <= length) ++k;
      const auto& frame = layout.frames[k];
      const std::string lost = "records >= " + std::to_string(frame.first_record) + " lost";
      if (length == frame.begin) {
        const std::string after = k == 0 ? "the header frame" : "frame " + std::to_string(k - 1);
        EXPECT_NE(what.find(ends + " after " + after + ": missing end marker (" + lost), std::string::npos) << what;
      } else {
        EXPECT_NE(what.find(ends + " inside frame " + std::to_string(k) + " (which starts at file byte " +
                            std::to_string(frame.begin) + "; " + lost + ")"),
                  std::string::npos)
            << what;
      }
    }
  }
}

long peak_rss_kib() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// A header frame of a real file, then `rest`.
std::string with_header(const std::string& good, const std::string& rest) {
  return good.substr(0, 8 + u32_at(good, 4)) + rest;
}

TEST_F(RecordFileDamageTest, FrameClaimingTwoToTheFortyBytesFailsFast) {
  const std::string good = slurp(write_plans("good.rec", 1));
  // A zstd frame header: magic, descriptor (8-byte content size, no single segment), window
  // descriptor, content size 2^40, then a raw block of 3 bytes.
  std::string frame;
  put_u32(frame, 0xFD2FB528u);
  frame += '\xC0';
  frame += '\x00';
  const std::uint64_t claimed = 1ull << 40;
  frame.append(reinterpret_cast<const char*>(&claimed), 8);
  frame += std::string("\x19\x00\x00xyz", 6);
  const fs::path bad = dir_ / "huge.rec";
  spit(bad, with_header(good, frame));
  const long rss_before = peak_rss_kib();
  const auto start = std::chrono::steady_clock::now();
  const std::string what = error_of(bad);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_NE(what.find("frame 0 at file byte " + std::to_string(8 + u32_at(good, 4)) + " (first record 0)"),
            std::string::npos)
      << what;
  EXPECT_NE(what.find("declares 1099511627776 uncompressed bytes"), std::string::npos) << what;
  EXPECT_LT(peak_rss_kib() - rss_before, 64 * 1024);
}

TEST_F(RecordFileDamageTest, FrameClaimingAGigabyteAllocatesOnlyWhatItHolds) {
  const std::string good = slurp(write_plans("good.rec", 1));
  std::string frame;
  put_u32(frame, 0xFD2FB528u);
  frame += '\xC0';
  frame += '\x00';
  const std::uint64_t claimed = 3ull << 29;  // 1.5 GiB, under the frame maximum
  frame.append(reinterpret_cast<const char*>(&claimed), 8);
  frame += std::string("\x19\x00\x00xyz", 6);
  const fs::path bad = dir_ / "big.rec";
  spit(bad, with_header(good, frame));
  const long rss_before = peak_rss_kib();
  const std::string what = error_of(bad);
  EXPECT_NE(what.find("frame 0 at file byte"), std::string::npos) << what;
  EXPECT_LT(peak_rss_kib() - rss_before, 256 * 1024) << "a 20-byte frame made the reader allocate its claim";
}

TEST_F(RecordFileDamageTest, RecordClaimingTwoGigabytesIsRefusedAtItsHeader) {
  const std::string good = slurp(write_plans("good.rec", 1));
  std::string content;
  put_u32(content, 0x80000000u);
  put_u32(content, mask_crc(crc32c(content.data(), 4)));
  content += "tiny";
  std::string compressed(ZSTD_compressBound(content.size()), '\0');
  compressed.resize(ZSTD_compress(compressed.data(), compressed.size(), content.data(), content.size(), 3));
  const fs::path bad = dir_ / "record.rec";
  spit(bad, with_header(good, compressed));
  const std::string what = error_of(bad);
  EXPECT_NE(what.find("record 0 at uncompressed byte 0 of the frame: record claims 2147483648 bytes"),
            std::string::npos)
      << what;
}

TEST_F(RecordFileDamageTest, ZstdGarbageIsACleanErrorWithTheFrameOffset) {
  const std::string good = slurp(write_plans("good.rec", 20, {.compression_level = 3, .frame_bytes = 700}));
  const Layout layout = layout_of(good);
  ASSERT_GE(layout.frames.size(), 3u);
  std::string corrupt = good;
  const auto& frame = layout.frames[2];
  for (std::size_t i = frame.begin + 12; i < frame.end; ++i) corrupt[i] = static_cast<char>(0xA5 ^ (i * 7));
  const fs::path bad = dir_ / "garbage.rec";
  spit(bad, corrupt);
  RecordFileError error("", -1, 0, "");
  const std::string what = error_of(bad, &error);
  EXPECT_NE(what.find("frame 2 at file byte " + std::to_string(frame.begin) + " (first record " +
                      std::to_string(frame.first_record) + ")"),
            std::string::npos)
      << what;
  EXPECT_EQ(error.frame_index(), 2);
}

// Plan, version 1, with a field more: the hash differs, the name and version do not.
struct PlanOtherHash : Plan {
  static constexpr std::string_view type_name = "Plan";
  std::string extra;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    Plan::fields(self, v);
    v("extra", self.extra);
  }
};

TEST_F(RecordFileDamageTest, HeaderMismatchesAreEachTheirOwnMessage) {
  const fs::path plans = write_plans("plans.rec", 2);
  try {
    RecordFileSource<Problem> source(plans);
    FAIL();
  } catch (const RecordFileError& e) {
    EXPECT_EQ(std::string(e.what()), plans.string() + ": holds Plan records, expected Problem records");
  }
  const fs::path other = dir_ / "other.rec";
  {
    RecordFileSink<PlanOtherHash> sink(other, "{}");
    sink.put(PlanOtherHash{});
    sink.close();
  }
  try {
    RecordFileSource<Plan> source(other);
    FAIL();
  } catch (const RecordFileError& e) {
    EXPECT_NE(std::string(e.what()).find(other.string() + ": schema hash mismatch: Plan version 1"), std::string::npos)
        << e.what();
  }
}

TEST_F(RecordFileDamageTest, StaleTemporariesOfTheSameOutputGoAtTheNextWrite) {
  const fs::path path = dir_ / "out.rec";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RecordFileSink<Plan> sink(path, "{}", {.compression_level = 1, .frame_bytes = 512});
    for (int i = 0; i < 50; ++i) sink.put(test::sample_plan(i));
    ::_exit(0);  // killed mid-write: its temporary stays
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  std::string stale;  // out.rec.tmp-CHILD-N (N counts this process's temporaries so far)
  for (const auto& entry : fs::directory_iterator(dir_)) stale = entry.path().filename().string();
  ASSERT_EQ(stale.rfind("out.rec.tmp-" + std::to_string(child) + "-", 0), 0u) << stale;
  // Not stale, or not this output's: a live process's temporary (PID 1 always runs), another
  // output's, a name that only looks alike.
  const std::vector<std::string> keep = {"out.rec.tmp-1-0", "other.rec.tmp-" + std::to_string(child) + "-0",
                                         "out.rec.tmp-" + std::to_string(child) + "-0.notes", "out.rec.tmp-x-1"};
  for (const auto& name : keep) spit(dir_ / name, "x");
  write_plans("out.rec", 2);
  EXPECT_FALSE(fs::exists(dir_ / stale));
  for (const auto& name : keep) EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  EXPECT_EQ(error_of(path), "");
}

TEST_F(RecordFileDamageTest, WriterRefusesAMissingFolderAndDoesNotCreateIt) {
  const fs::path missing = dir_ / "no" / "such" / "folder";
  try {
    RecordFileSink<Plan> sink(missing / "x.rec", "{}");
    FAIL() << "wrote into a folder that does not exist";
  } catch (const OutputFileError& e) {
    EXPECT_EQ(std::string(e.what()), (missing / "x.rec").string() + ": folder " + missing.string() + " does not exist");
  }
  EXPECT_FALSE(fs::exists(dir_ / "no"));
  spit(dir_ / "plain", "x");
  EXPECT_THROW(RecordFileSink<Plan>(dir_ / "plain" / "x.rec", "{}"), OutputFileError);
}

TEST(BinaryDecoder, CountOfStructsIsBoundedByTheirSmallestEncoding) {
  // A LabeledPlan whose labels count claims 100 million StepLabels in a 200-byte payload: each
  // StepLabel takes at least 8 bytes, so the count is refused before anything is allocated.
  std::string payload = encode_record(LabeledPlan{});
  const std::size_t labels_at = encode_record(Plan{}).size();
  const std::uint32_t count = 100'000'000;
  std::memcpy(payload.data() + labels_at, &count, 4);
  payload += std::string(200, '\0');
  try {
    decode_record<LabeledPlan>(payload);
    FAIL();
  } catch (const DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'labels'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("length 100000000 exceeds"), std::string::npos) << e.what();
  }
  EXPECT_EQ(min_encoded_size<StepLabel>(), 8u);
  EXPECT_EQ(min_encoded_size<Attribute>(), 12u);
}

}  // namespace
}  // namespace explica::formats
