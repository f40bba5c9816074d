#pragma once
// The on-disk layout of a record file, shared by its reader and writer.
//
//   [skippable zstd frame 0x184D2A5E: "EXPLREC\x01" + FileHeader + masked CRC32C]
//   [zstd frame]*   each decompresses to whole framed records:
//                     u32 length | masked CRC32C(length) | payload | masked CRC32C(payload)
//   [skippable zstd frame 0x184D2A5F: "EXPLEND\x01" + FileFooter + masked CRC32C]
//
// The file is a valid zstd stream (zstdcat prints the framed records).  Frames are independent,
// so a reader holds one frame at a time and memory stays flat.  FileFooter::content_hash covers
// the uncompressed records only (length + payload of each), so it does not depend on the
// compression level or frame size; FileFooter::file_hash covers every byte before the footer, so
// a flipped bit that zstd would ignore (an unused header bit) is still caught.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace explica::formats {

inline constexpr std::uint32_t kHeaderFrameMagic = 0x184D2A5Eu;
inline constexpr std::uint32_t kFooterFrameMagic = 0x184D2A5Fu;
inline constexpr std::uint32_t kZstdFrameMagic = 0xFD2FB528u;
inline constexpr std::string_view kHeaderTag = std::string_view("EXPLREC\x01", 8);
inline constexpr std::string_view kFooterTag = std::string_view("EXPLEND\x01", 8);
inline constexpr std::uint32_t kRecordFileFormatVersion = 1;
inline constexpr std::uint32_t kMaxRecordBytes = 1u << 30;

struct FileHeader {
  static constexpr std::string_view type_name = "RecordFileHeader";
  std::uint32_t format_version = kRecordFileFormatVersion;
  std::string record_type;
  std::uint32_t schema_version = 0;
  std::uint64_t schema_hash = 0;
  std::string schema_text;
  std::string writer_version;
  std::string parameters;  // canonical JSON of what made the file (stage, parameters, seed, inputs)
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("format_version", self.format_version);
    v("record_type", self.record_type);
    v("schema_version", self.schema_version);
    v("schema_hash", self.schema_hash);
    v("schema_text", self.schema_text);
    v("writer_version", self.writer_version);
    v("parameters", self.parameters);
  }
};

struct FileFooter {
  static constexpr std::string_view type_name = "RecordFileFooter";
  std::uint64_t record_count = 0;
  std::uint64_t payload_bytes = 0;  // sum of record payload sizes, uncompressed
  std::string content_hash;         // XXH3-128 over (u32 length, payload) of every record
  std::string file_hash;            // XXH3-128 over every file byte before the footer frame
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("record_count", self.record_count);
    v("payload_bytes", self.payload_bytes);
    v("content_hash", self.content_hash);
    v("file_hash", self.file_hash);
  }
};

// The most uncompressed bytes one zstd frame may hold: the writer closes a frame once it holds
// frame_bytes (256 KiB by default), so a frame is at most that plus one record of at most
// kMaxRecordBytes.  A reader refuses a frame that declares or decompresses to more without
// allocating for it.
inline constexpr std::uint64_t kMaxFrameBytes = 2ull * kMaxRecordBytes;

// Where in a record file something went wrong.  Offsets named "file byte" count bytes of the
// file as it is on disk (the compressed zstd stream); "uncompressed byte" counts inside one
// decompressed frame.
struct RecordFilePlace {
  std::int64_t record_index = -1;  // the record, or the first record of the damaged frame; -1: none
  std::int64_t frame_index = -1;   // 0-based among the compressed record frames; -1: header, end marker, file
  std::uint64_t file_offset = 0;   // file byte where the damaged part starts (0 when not about a place)
};

// Every failure to read a record file: names the file and where in it.
class RecordFileError : public std::runtime_error {
 public:
  RecordFileError(const std::string& path, std::int64_t record_index, std::uint64_t file_offset,
                  const std::string& what)
      : std::runtime_error(describe(path, record_index, file_offset, what)),
        place_{record_index, -1, file_offset} {}
  // `message` already says where ("frame 3 at file byte 4096 (first record 120): ...").
  RecordFileError(const std::string& path, RecordFilePlace place, const std::string& message)
      : std::runtime_error(path + ": " + message), place_(place) {}
  std::int64_t record_index() const { return place_.record_index; }  // -1 when not inside a record
  std::uint64_t file_offset() const { return place_.file_offset; }
  std::int64_t frame_index() const { return place_.frame_index; }

 private:
  static std::string describe(const std::string& path, std::int64_t record, std::uint64_t offset,
                              const std::string& what) {
    std::string where = path + ": ";
    if (record >= 0) where += "record " + std::to_string(record) + ", ";
    return where + "byte " + std::to_string(offset) + ": " + what;
  }
  RecordFilePlace place_;
};

}  // namespace explica::formats
