#pragma once
// Writes a record file atomically: records go to a temporary file beside the target, which is
// fsynced and renamed over the target by commit() (formats/output_files.hpp's OutputFile: a
// symbolic link is written through, a character device or FIFO such as /dev/null in place).  A writer destroyed before commit() (an
// exception, a stage that failed) removes its temporary file; a killed process leaves only a
// temporary file without an end marker, which no reader accepts, and which the next writer of
// the same target removes (formats/output_files.hpp).  The target's folder must exist.
#include <zstd.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "formats/content_hash.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_format.hpp"

namespace explica::formats {

struct RecordFileWriterOptions {
  int compression_level = 3;
  std::size_t frame_bytes = 256 * 1024;  // uncompressed bytes per zstd frame
};

class RecordFileWriter {
 public:
  RecordFileWriter(std::filesystem::path path, FileHeader header, RecordFileWriterOptions options = {});
  ~RecordFileWriter();
  RecordFileWriter(const RecordFileWriter&) = delete;
  RecordFileWriter& operator=(const RecordFileWriter&) = delete;

  void append(std::string_view payload);
  // Flushes, writes the end marker, fsyncs and renames into place.  Returns the footer.
  FileFooter commit();
  void abandon();  // removes the temporary file; the target is left as it was

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t records_written() const { return footer_.record_count; }

 private:
  void flush_frame();
  void write_bytes(std::string_view bytes);
  void write_skippable(std::uint32_t magic, std::string_view tag, const std::string& encoded);

  std::filesystem::path path_;
  OutputFile output_;
  RecordFileWriterOptions options_;
  ZSTD_CCtx* cctx_ = nullptr;
  std::string frame_;
  std::string compressed_;
  ContentHasher content_hasher_;
  ContentHasher file_hasher_;
  FileFooter footer_;
  bool finished_ = false;
};

}  // namespace explica::formats
