#pragma once
// Reads a record file as a stream: one zstd frame in memory at a time, every framing CRC,
// zstd checksum, the record count and both hashes checked.  Any defect throws RecordFileError
// naming the file and where: the damaged frame's index, the file byte where it starts (the
// offset in the compressed file, as `dd skip=` counts) and the first record it holds; for a
// record inside it also the record and its uncompressed byte within the frame; for a cut file
// "file ends at byte N inside frame K (records >= R lost)".  A file never reads as a silent
// prefix.  No length read from the file sizes an allocation before it is checked against the
// bytes that are there or a documented maximum (kMaxFrameBytes, kMaxRecordBytes).
#include <zstd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "formats/content_hash.hpp"
#include "formats/record_file_format.hpp"

namespace explica::formats {

class RecordFileReader {
 public:
  explicit RecordFileReader(std::filesystem::path path);
  ~RecordFileReader();
  RecordFileReader(const RecordFileReader&) = delete;
  RecordFileReader& operator=(const RecordFileReader&) = delete;

  const FileHeader& header() const { return header_; }
  // The next record's payload, valid until the next call; false at the verified end.
  bool next(std::string_view& payload);
  // Only after next() returned false.
  const FileFooter& footer() const { return footer_; }
  std::uint64_t records_read() const { return records_read_; }
  const std::string& path_string() const { return path_string_; }

  // Throws RecordFileError: in_record, about the record next() returned last (where it is);
  // else about the whole file ("PATH: WHAT", e.g. a record type this build does not know).
  [[noreturn]] void fail(const std::string& what, bool in_record = true) const;

  // Header and end marker without reading the records (the end marker is at a fixed place
  // from the end); `records stat` uses it.  Does not verify the records in between.
  static std::pair<FileHeader, FileFooter> read_header_and_footer(const std::filesystem::path& path);

 private:
  bool fill();                         // more bytes into input_; false at end of file
  bool ensure_input(std::size_t n);    // at least n unread bytes; false if the file ends first
  std::uint32_t peek_u32();
  std::string read_exact(std::size_t n);
  void consume(std::size_t n);
  void read_header_frame();
  void read_footer_frame();
  bool decode_next_frame();            // false when the footer was reached and checked
  void scan_record_headers(std::size_t produced);  // checks framing as a frame decompresses
  std::uint64_t file_end() const { return input_file_offset_ + input_.size(); }  // bytes read so far
  std::string frame_where() const;
  [[noreturn]] void fail_at(std::uint64_t offset, const std::string& what) const;  // header / end marker
  [[noreturn]] void fail_frame(const std::string& what) const;
  [[noreturn]] void fail_record(std::uint64_t record, std::size_t frame_pos, const std::string& what) const;
  [[noreturn]] void fail_truncated_in_frame() const;

  std::filesystem::path path_;
  std::string path_string_;
  std::FILE* file_ = nullptr;
  ZSTD_DCtx* dctx_ = nullptr;
  std::string input_;
  std::size_t input_pos_ = 0;
  std::uint64_t input_file_offset_ = 0;  // file offset of input_[0]
  std::uint64_t file_size_ = 0;          // at open; only sizes the read chunks
  std::string frame_;
  std::size_t frame_pos_ = 0;
  std::uint64_t frame_file_offset_ = 0;
  std::int64_t frame_index_ = -1;        // of the frame in frame_
  std::uint64_t frame_first_record_ = 0;
  std::size_t scan_pos_ = 0;             // next record header scan_record_headers checks
  std::uint64_t scanned_records_ = 0;    // records of frame_ whose headers it checked
  std::size_t last_record_pos_ = 0;      // frame_ offset of the record next() returned last
  FileHeader header_;
  FileFooter footer_;
  ContentHasher content_hasher_;
  ContentHasher file_hasher_;
  std::uint64_t records_read_ = 0;
  std::uint64_t payload_bytes_ = 0;
  bool at_end_ = false;
};

}  // namespace explica::formats
