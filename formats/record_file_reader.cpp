#include "formats/record_file_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "formats/binary_codec.hpp"
#include "formats/crc32c.hpp"

namespace explica::formats {
namespace {

constexpr std::size_t kReadChunk = 1 << 20;
constexpr std::uint32_t kMaxHeaderBytes = 64u << 20;
constexpr std::uint32_t kMaxFooterBytes = 1u << 16;

std::uint32_t load_u32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

std::string hex32(std::uint32_t v) {
  char text[11];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

// Checks tag and CRC of a skippable frame's content and decodes the struct it carries.
template <class T>
std::string decode_control_frame(std::string_view content, std::string_view tag, T& out) {
  if (content.size() < tag.size() + 4) return "too short";
  if (content.substr(0, tag.size()) != tag) return "wrong tag";
  const std::string_view body = content.substr(0, content.size() - 4);
  if (mask_crc(crc32c(body)) != load_u32(content.data() + content.size() - 4)) return "checksum mismatch";
  try {
    decode_record(body.substr(tag.size()), out);
  } catch (const DecodeError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

RecordFileReader::RecordFileReader(std::filesystem::path path)
    : path_(std::move(path)), path_string_(path_.string()) {
  file_ = std::fopen(path_.c_str(), "rb");
  if (!file_) throw RecordFileError(path_string_, -1, 0, std::string("cannot open: ") + std::strerror(errno));
  dctx_ = ZSTD_createDCtx();
  std::error_code size_error;
  file_size_ = std::filesystem::file_size(path_, size_error);
  if (size_error) file_size_ = 0;  // e.g. a pipe: read in whole chunks
  try {
    read_header_frame();
  } catch (...) {
    std::fclose(file_);
    ZSTD_freeDCtx(dctx_);
    throw;
  }
}

RecordFileReader::~RecordFileReader() {
  if (file_) std::fclose(file_);
  ZSTD_freeDCtx(dctx_);
}

void RecordFileReader::fail(const std::string& what, bool in_record) const {
  const std::uint64_t offset = in_record ? frame_file_offset_ : input_file_offset_ + input_pos_;
  throw RecordFileError(path_string_, in_record ? static_cast<std::int64_t>(records_read_) : -1, offset, what);
}

bool RecordFileReader::fill() {
  if (input_pos_ > 0) {
    input_.erase(0, input_pos_);
    input_file_offset_ += input_pos_;
    input_pos_ = 0;
  }
  // Small files (a plan model, a manifest's inputs) should not pay for clearing a 1 MiB chunk.
  const std::uint64_t unread = file_size_ > input_file_offset_ + input_.size() ? file_size_ - input_file_offset_ - input_.size() : 0;
  const std::size_t chunk = static_cast<std::size_t>(std::clamp<std::uint64_t>(unread, 4096, kReadChunk));
  const std::size_t old = input_.size();
  input_.resize(old + chunk);
  const std::size_t n = std::fread(input_.data() + old, 1, chunk, file_);
  input_.resize(old + n);
  if (n == 0 && std::ferror(file_)) fail(std::string("read error: ") + std::strerror(errno), false);
  return n > 0;
}

bool RecordFileReader::ensure_input(std::size_t n) {
  while (input_.size() - input_pos_ < n)
    if (!fill()) return false;
  return true;
}

std::uint32_t RecordFileReader::peek_u32() { return load_u32(input_.data() + input_pos_); }

void RecordFileReader::consume(std::size_t n) {
  file_hasher_.update(input_.data() + input_pos_, n);
  input_pos_ += n;
}

void RecordFileReader::read_header_frame() {
  if (!ensure_input(8) || peek_u32() != kHeaderFrameMagic)
    fail("not an explica record file (no header frame at the start)", false);
  const std::uint32_t size = load_u32(input_.data() + input_pos_ + 4);
  if (size > kMaxHeaderBytes) fail("header frame claims " + std::to_string(size) + " bytes", false);
  if (!ensure_input(8 + std::size_t{size})) fail("file ends inside the header", false);
  const std::string problem =
      decode_control_frame(std::string_view(input_).substr(input_pos_ + 8, size), kHeaderTag, header_);
  if (!problem.empty()) fail("bad header: " + problem, false);
  if (header_.format_version != kRecordFileFormatVersion)
    fail("unknown record file format version " + std::to_string(header_.format_version), false);
  consume(8 + std::size_t{size});
}

void RecordFileReader::read_footer_frame() {
  if (!ensure_input(8)) fail("file ends inside the end marker", false);
  const std::uint32_t size = load_u32(input_.data() + input_pos_ + 4);
  if (size > kMaxFooterBytes) fail("end marker claims " + std::to_string(size) + " bytes", false);
  if (!ensure_input(8 + std::size_t{size})) fail("file ends inside the end marker", false);
  const std::string problem =
      decode_control_frame(std::string_view(input_).substr(input_pos_ + 8, size), kFooterTag, footer_);
  if (!problem.empty()) fail("bad end marker: " + problem, false);
  const std::string file_hash = file_hasher_.hex_digest();
  if (footer_.record_count != records_read_)
    fail("end marker counts " + std::to_string(footer_.record_count) + " records, the file holds " +
             std::to_string(records_read_),
         false);
  if (footer_.payload_bytes != payload_bytes_) fail("end marker's payload size disagrees with the records", false);
  if (footer_.content_hash != content_hasher_.hex_digest()) fail("content hash mismatch", false);
  if (footer_.file_hash != file_hash) fail("file hash mismatch: bytes before the end marker were altered", false);
  input_pos_ += 8 + std::size_t{size};
  if (ensure_input(1)) fail("data after the end marker", false);
}

bool RecordFileReader::decode_next_frame() {
  frame_.clear();
  frame_pos_ = 0;
  frame_file_offset_ = input_file_offset_ + input_pos_;
  if (!ensure_input(4))
    fail("missing end marker after " + std::to_string(records_read_) +
             " records: the file is truncated or was never completed",
         false);
  const std::uint32_t magic = peek_u32();
  if (magic == kFooterFrameMagic) {
    read_footer_frame();
    return false;
  }
  if (magic != kZstdFrameMagic) fail("expected a compressed frame or the end marker, found " + hex32(magic));

  ZSTD_DCtx_reset(dctx_, ZSTD_reset_session_only);
  std::size_t produced = 0;
  std::size_t capacity = 0;
  // Our writer declares each frame's size (ZSTD_compress2 does); sizing the buffer once spares a
  // large record the copies of repeated doubling.  zstd itself checks the declared size.
  ensure_input(18);  // ZSTD_FRAMEHEADERSIZE_MAX (only declared for static linking)
  const unsigned long long declared =
      ZSTD_getFrameContentSize(input_.data() + input_pos_, input_.size() - input_pos_);
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != ZSTD_CONTENTSIZE_ERROR && declared <= 2ull * kMaxRecordBytes) {
    capacity = static_cast<std::size_t>(declared) + ZSTD_DStreamOutSize();
    frame_.resize(capacity);
  }
  for (;;) {
    if (input_pos_ == input_.size() && !fill()) fail("file ends inside a compressed frame");
    if (capacity - produced < ZSTD_DStreamOutSize()) {
      capacity = std::max<std::size_t>(capacity * 2, 2 * ZSTD_DStreamOutSize());
      if (capacity > 2ull * kMaxRecordBytes) fail("compressed frame decompresses to more than 2 GiB");
      frame_.resize(capacity);
    }
    ZSTD_inBuffer in{input_.data() + input_pos_, input_.size() - input_pos_, 0};
    ZSTD_outBuffer out{frame_.data(), capacity, produced};
    const std::size_t r = ZSTD_decompressStream(dctx_, &out, &in);
    consume(in.pos);
    produced = out.pos;
    if (ZSTD_isError(r)) fail(std::string("corrupt compressed frame: ") + ZSTD_getErrorName(r));
    if (r == 0) break;
  }
  frame_.resize(produced);
  if (produced == 0) fail("empty compressed frame");
  return true;
}

bool RecordFileReader::next(std::string_view& payload) {
  if (at_end_) return false;
  if (frame_pos_ == frame_.size() && !decode_next_frame()) {
    at_end_ = true;
    return false;
  }
  const char* p = frame_.data() + frame_pos_;
  const std::size_t remaining = frame_.size() - frame_pos_;
  const std::string where = " (uncompressed offset " + std::to_string(frame_pos_) + " in its frame)";
  if (remaining < 8) fail("record header cut off at the end of its frame" + where);
  const std::uint32_t length = load_u32(p);
  if (mask_crc(crc32c(p, 4)) != load_u32(p + 4)) fail("length checksum mismatch" + where);
  if (length > kMaxRecordBytes || remaining - 8 < std::size_t{length} + 4)
    fail("record runs past the end of its frame" + where);
  payload = std::string_view(p + 8, length);
  if (mask_crc(crc32c(payload)) != load_u32(p + 8 + length)) fail("payload checksum mismatch" + where);
  content_hasher_.update(p, 4);
  content_hasher_.update(payload);
  frame_pos_ += 12 + std::size_t{length};
  payload_bytes_ += length;
  ++records_read_;
  return true;
}

std::pair<FileHeader, FileFooter> RecordFileReader::read_header_and_footer(const std::filesystem::path& path) {
  RecordFileReader reader(path);
  FileFooter footer;
  // The footer's encoded size is fixed: tag, two u64, two 32-digit hex strings, CRC.
  constexpr long kFooterFrameBytes = 8 + 8 + 8 + 8 + (4 + 32) + (4 + 32) + 4;
  std::string tail(kFooterFrameBytes, '\0');
  if (std::fseek(reader.file_, -kFooterFrameBytes, SEEK_END) != 0 ||
      std::fread(tail.data(), 1, tail.size(), reader.file_) != tail.size())
    throw RecordFileError(reader.path_string_, -1, 0, "missing end marker: the file is truncated");
  if (load_u32(tail.data()) != kFooterFrameMagic || load_u32(tail.data() + 4) != kFooterFrameBytes - 8)
    throw RecordFileError(reader.path_string_, -1, 0, "missing end marker: the file is truncated or was never completed");
  const std::string problem = decode_control_frame(std::string_view(tail).substr(8), kFooterTag, footer);
  if (!problem.empty()) throw RecordFileError(reader.path_string_, -1, 0, "bad end marker: " + problem);
  return {reader.header_, footer};
}

}  // namespace explica::formats
