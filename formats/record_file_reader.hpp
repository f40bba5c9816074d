#pragma once
// Reads a record file as a stream: one zstd frame in memory at a time, every framing CRC,
// zstd checksum, the record count and both hashes checked.  Any defect throws RecordFileError
// naming the file, the record and the byte offset; a file never reads as a silent prefix.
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
  FileHeader header_;
  FileFooter footer_;
  ContentHasher content_hasher_;
  ContentHasher file_hasher_;
  std::uint64_t records_read_ = 0;
  std::uint64_t payload_bytes_ = 0;
  bool at_end_ = false;
};

}  // namespace explica::formats
