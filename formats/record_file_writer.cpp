#include "formats/record_file_writer.hpp"

#include <cerrno>
#include <cstring>
#include <new>

#include "formats/binary_codec.hpp"
#include "formats/crc32c.hpp"
#include "formats/output_files.hpp"

namespace explica::formats {
namespace {

void append_u32(std::string& out, std::uint32_t value) {
  char bytes[4];
  std::memcpy(bytes, &value, 4);
  out.append(bytes, 4);
}

}  // namespace

RecordFileWriter::RecordFileWriter(std::filesystem::path path, FileHeader header, RecordFileWriterOptions options)
    : path_(std::move(path)), output_(path_), options_(options) {
  // A constructor that throws (the header cannot be written: a full disk) runs no destructor, so
  // it gives back here what it took: the temporary file (output_'s own destructor) and the zstd
  // context.
  try {
    cctx_ = ZSTD_createCCtx();
    if (!cctx_) throw std::bad_alloc();
    ZSTD_CCtx_setParameter(cctx_, ZSTD_c_compressionLevel, options_.compression_level);
    ZSTD_CCtx_setParameter(cctx_, ZSTD_c_checksumFlag, 1);
    frame_.reserve(options_.frame_bytes + 64 * 1024);
    header.format_version = kRecordFileFormatVersion;
    write_skippable(kHeaderFrameMagic, kHeaderTag, encode_record(header));
  } catch (...) {
    abandon();
    ZSTD_freeCCtx(cctx_);
    cctx_ = nullptr;
    throw;
  }
}

RecordFileWriter::~RecordFileWriter() {
  if (!finished_) abandon();
  ZSTD_freeCCtx(cctx_);
}

void RecordFileWriter::append(std::string_view payload) {
  if (finished_) throw std::logic_error("append to a committed record file");
  if (payload.size() > kMaxRecordBytes) throw std::length_error("record larger than 1 GiB");
  const auto length = static_cast<std::uint32_t>(payload.size());
  const std::size_t start = frame_.size();
  append_u32(frame_, length);
  append_u32(frame_, mask_crc(crc32c(frame_.data() + start, 4)));
  frame_.append(payload);
  append_u32(frame_, mask_crc(crc32c(payload)));
  content_hasher_.update(frame_.data() + start, 4);
  content_hasher_.update(payload);
  ++footer_.record_count;
  footer_.payload_bytes += payload.size();
  if (frame_.size() >= options_.frame_bytes) flush_frame();
}

void RecordFileWriter::flush_frame() {
  if (frame_.empty()) return;
  compressed_.resize(ZSTD_compressBound(frame_.size()));
  const std::size_t n = ZSTD_compress2(cctx_, compressed_.data(), compressed_.size(), frame_.data(), frame_.size());
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  write_bytes(std::string_view(compressed_.data(), n));
  frame_.clear();
}

void RecordFileWriter::write_bytes(std::string_view bytes) {
  file_hasher_.update(bytes);
  output_.write(bytes);
}

void RecordFileWriter::write_skippable(std::uint32_t magic, std::string_view tag, const std::string& encoded) {
  std::string content(tag);
  content += encoded;
  append_u32(content, mask_crc(crc32c(content)));
  std::string frame;
  append_u32(frame, magic);
  append_u32(frame, static_cast<std::uint32_t>(content.size()));
  frame += content;
  write_bytes(frame);
}

FileFooter RecordFileWriter::commit() {
  if (finished_) throw std::logic_error("record file committed twice");
  flush_frame();
  footer_.content_hash = content_hasher_.hex_digest();
  footer_.file_hash = file_hasher_.hex_digest();
  write_skippable(kFooterFrameMagic, kFooterTag, encode_record(footer_));
  output_.commit();
  finished_ = true;
  return footer_;
}

void RecordFileWriter::abandon() {
  output_.abandon();
  finished_ = true;
}

}  // namespace explica::formats
