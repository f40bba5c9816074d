#include "formats/record_file_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "formats/binary_codec.hpp"
#include "formats/crc32c.hpp"
#include "formats/text_file.hpp"

namespace explica::formats {
namespace {

constexpr std::size_t kReadChunk = 1 << 20;
constexpr std::uint32_t kMaxHeaderBytes = 64u << 20;
constexpr std::uint32_t kMaxFooterBytes = 1u << 16;
// The most a frame's declared size may pre-allocate; bigger frames grow as they decompress.
constexpr std::uint64_t kPresizeBytes = 64u << 20;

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
  // The one reader of a user's files (text_file.hpp): a regular file, or an error saying what it
  // is (a FIFO would otherwise block here, or be read as a stream of no known size).
  try {
    InputFile input(path_string_, "record file");
    file_size_ = input.size();
    file_ = input.release_to_stdio();
  } catch (const TextFileError& e) {
    throw RecordFileError(path_string_, RecordFilePlace{}, e.reason());
  }
  dctx_ = ZSTD_createDCtx();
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
  if (in_record && records_read_ > 0 && frame_index_ >= 0) fail_record(records_read_ - 1, last_record_pos_, what);
  throw RecordFileError(path_string_, RecordFilePlace{}, what);
}

std::string RecordFileReader::frame_where() const {
  return "frame " + std::to_string(frame_index_) + " at file byte " + std::to_string(frame_file_offset_) +
         " (first record " + std::to_string(frame_first_record_) + ")";
}

void RecordFileReader::fail_at(std::uint64_t offset, const std::string& what) const {
  throw RecordFileError(path_string_, RecordFilePlace{-1, -1, offset}, "file byte " + std::to_string(offset) + ": " + what);
}

void RecordFileReader::fail_frame(const std::string& what) const {
  throw RecordFileError(path_string_,
                        RecordFilePlace{static_cast<std::int64_t>(frame_first_record_), frame_index_, frame_file_offset_},
                        frame_where() + ": " + what);
}

void RecordFileReader::fail_record(std::uint64_t record, std::size_t frame_pos, const std::string& what) const {
  throw RecordFileError(path_string_, RecordFilePlace{static_cast<std::int64_t>(record), frame_index_, frame_file_offset_},
                        frame_where() + ": record " + std::to_string(record) + " at uncompressed byte " +
                            std::to_string(frame_pos) + " of the frame: " + what);
}

void RecordFileReader::fail_truncated_in_frame() const {
  throw RecordFileError(path_string_,
                        RecordFilePlace{static_cast<std::int64_t>(frame_first_record_), frame_index_, frame_file_offset_},
                        "file ends at byte " + std::to_string(file_end()) + " inside frame " +
                            std::to_string(frame_index_) + " (which starts at file byte " +
                            std::to_string(frame_file_offset_) + "; records >= " +
                            std::to_string(frame_first_record_) + " lost)");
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
  if (n == 0 && std::ferror(file_)) fail_at(file_end(), std::string("read error: ") + std::strerror(errno));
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
  if (!ensure_input(8)) {
    const std::size_t have = input_.size() - input_pos_;
    std::string magic(4, '\0');
    std::memcpy(magic.data(), &kHeaderFrameMagic, 4);
    if (have == 0) fail_at(0, "empty file: not an explica record file");
    if (std::string_view(input_).substr(0, std::min<std::size_t>(have, 4)) != std::string_view(magic).substr(0, std::min<std::size_t>(have, 4)))
      fail_at(0, "not an explica record file (no header frame at the start)");
    throw RecordFileError(path_string_, RecordFilePlace{-1, -1, 0},
                          "file ends at byte " + std::to_string(file_end()) + " inside the header frame (no records)");
  }
  if (peek_u32() != kHeaderFrameMagic) fail_at(0, "not an explica record file (no header frame at the start)");
  const std::uint32_t size = load_u32(input_.data() + input_pos_ + 4);
  if (size > kMaxHeaderBytes)
    fail_at(0, "header frame claims " + std::to_string(size) + " bytes, more than the " +
                   std::to_string(kMaxHeaderBytes >> 20) + " MiB a header may hold");
  if (!ensure_input(8 + std::size_t{size}))
    throw RecordFileError(path_string_, RecordFilePlace{-1, -1, 0},
                          "file ends at byte " + std::to_string(file_end()) + " inside the header frame (bytes 0 to " +
                              std::to_string(8 + std::uint64_t{size}) + "; no records)");
  const std::string problem =
      decode_control_frame(std::string_view(input_).substr(input_pos_ + 8, size), kHeaderTag, header_);
  if (!problem.empty()) fail_at(0, "bad header frame: " + problem);
  if (header_.format_version != kRecordFileFormatVersion)
    fail_at(0, "unknown record file format version " + std::to_string(header_.format_version) +
                   " (this build reads version " + std::to_string(kRecordFileFormatVersion) + ")");
  consume(8 + std::size_t{size});
}

void RecordFileReader::read_footer_frame() {
  const std::uint64_t at = frame_file_offset_;
  auto truncated = [&] {
    throw RecordFileError(path_string_, RecordFilePlace{static_cast<std::int64_t>(records_read_), -1, at},
                          "file ends at byte " + std::to_string(file_end()) +
                              " inside the end marker (which starts at file byte " + std::to_string(at) + "; the " +
                              std::to_string(records_read_) + " records before it cannot be verified)");
  };
  if (!ensure_input(8)) truncated();
  const std::uint32_t size = load_u32(input_.data() + input_pos_ + 4);
  if (size > kMaxFooterBytes) fail_at(at, "end marker claims " + std::to_string(size) + " bytes, more than the 64 KiB it may hold");
  if (!ensure_input(8 + std::size_t{size})) truncated();
  const std::string problem =
      decode_control_frame(std::string_view(input_).substr(input_pos_ + 8, size), kFooterTag, footer_);
  if (!problem.empty()) fail_at(at, "bad end marker: " + problem);
  const std::string file_hash = file_hasher_.hex_digest();
  if (footer_.record_count != records_read_)
    fail_at(at, "end marker counts " + std::to_string(footer_.record_count) + " records, the file holds " +
                    std::to_string(records_read_));
  if (footer_.payload_bytes != payload_bytes_) fail_at(at, "end marker's payload size disagrees with the records");
  if (footer_.content_hash != content_hasher_.hex_digest()) fail_at(at, "content hash mismatch");
  if (footer_.file_hash != file_hash)
    fail_at(at, "file hash mismatch: a byte in file bytes 0 to " + std::to_string(at) +
                    " (before the end marker) was altered that neither zstd nor the record checksums detect; "
                    "every record decoded, but the file is not as written");
  input_pos_ += 8 + std::size_t{size};
  if (ensure_input(1)) fail_at(at + 8 + size, "data after the end marker");
}

bool RecordFileReader::decode_next_frame() {
  frame_.clear();
  frame_pos_ = 0;
  scan_pos_ = 0;
  scanned_records_ = 0;
  frame_file_offset_ = input_file_offset_ + input_pos_;
  frame_first_record_ = records_read_;
  if (!ensure_input(4)) {
    if (input_.size() == input_pos_)
      throw RecordFileError(
          path_string_, RecordFilePlace{static_cast<std::int64_t>(records_read_), -1, frame_file_offset_},
          "file ends at byte " + std::to_string(file_end()) + " after " +
              (frame_index_ < 0 ? std::string("the header frame") : "frame " + std::to_string(frame_index_)) +
              ": missing end marker (records >= " + std::to_string(records_read_) +
              " lost, if there were any; the file is truncated or was never completed)");
    std::string footer_magic(4, '\0');
    std::memcpy(footer_magic.data(), &kFooterFrameMagic, 4);
    if (footer_magic.compare(0, input_.size() - input_pos_, input_, input_pos_, std::string::npos) == 0)
      read_footer_frame();  // throws: the file ends inside the end marker
    ++frame_index_;
    fail_truncated_in_frame();
  }
  const std::uint32_t magic = peek_u32();
  if (magic == kFooterFrameMagic) {
    read_footer_frame();
    return false;
  }
  ++frame_index_;
  if (magic != kZstdFrameMagic) fail_frame("expected a compressed frame or the end marker, found " + hex32(magic));

  // zstd ignores the frame header descriptor's unused bit (bit 4); our writer never sets it,
  // so a set bit is damage that zstd would let through to the file hash, which cannot say where.
  if (ensure_input(5) && (static_cast<unsigned char>(input_[input_pos_ + 4]) & 0x10) != 0)
    fail_frame("corrupt compressed frame header (its unused bit is set)");
  ZSTD_DCtx_reset(dctx_, ZSTD_reset_session_only);
  std::size_t produced = 0;
  std::size_t capacity = 0;
  // Our writer declares each frame's size (ZSTD_compress2 does).  A declared size above the
  // maximum fails at once; below it, it sizes the buffer only up to kPresizeBytes (a few bytes
  // may declare gigabytes), and the buffer grows beyond that only as zstd really produces output.
  ensure_input(18);  // ZSTD_FRAMEHEADERSIZE_MAX (only declared for static linking)
  const unsigned long long declared =
      ZSTD_getFrameContentSize(input_.data() + input_pos_, input_.size() - input_pos_);
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != ZSTD_CONTENTSIZE_ERROR) {
    if (declared > kMaxFrameBytes)
      fail_frame("declares " + std::to_string(declared) + " uncompressed bytes, more than the " +
                 std::to_string(kMaxFrameBytes >> 30) + " GiB a frame may hold");
    // Nor beyond what the file's remaining bytes plausibly hold (a damaged size field would
    // otherwise zero-fill 64 MiB for a frame of a few bytes); a frame that really compresses
    // better grows the buffer by doubling below.  file_size_ is 0 for a pipe: no bound then.
    std::uint64_t presize = std::min<unsigned long long>(declared, kPresizeBytes);
    const std::uint64_t remaining = file_size_ > frame_file_offset_ ? file_size_ - frame_file_offset_ : 0;
    if (file_size_ > 0) presize = std::min<std::uint64_t>(presize, std::max<std::uint64_t>(1u << 20, 32 * remaining));
    capacity = static_cast<std::size_t>(presize) + ZSTD_DStreamOutSize();
    frame_.resize(capacity);
  }
  for (;;) {
    if (input_pos_ == input_.size() && !fill()) fail_truncated_in_frame();
    if (capacity - produced < ZSTD_DStreamOutSize()) {
      capacity = std::min<std::size_t>(std::max<std::size_t>(capacity * 2, 2 * ZSTD_DStreamOutSize()),
                                       kMaxFrameBytes + ZSTD_DStreamOutSize());
      frame_.resize(capacity);
    }
    ZSTD_inBuffer in{input_.data() + input_pos_, input_.size() - input_pos_, 0};
    ZSTD_outBuffer out{frame_.data(), capacity, produced};
    const std::size_t r = ZSTD_decompressStream(dctx_, &out, &in);
    consume(in.pos);
    produced = out.pos;
    if (ZSTD_isError(r)) fail_frame(std::string("corrupt compressed data (zstd: ") + ZSTD_getErrorName(r) + ")");
    if (produced > kMaxFrameBytes)
      fail_frame("decompresses to more than the " + std::to_string(kMaxFrameBytes >> 30) + " GiB a frame may hold");
    scan_record_headers(produced);
    if (r == 0) break;
  }
  frame_.resize(produced);
  if (produced == 0) fail_frame("empty compressed frame (a frame holds at least one record)");
  if (scan_pos_ != produced)
    fail_record(frame_first_record_ + scanned_records_, scan_pos_, "record cut off at the end of its frame");
  return true;
}

// Walks the record headers (length and its CRC) of the part of frame_ decompressed so far, so
// that a damaged frame fails at its first bad record instead of after growing to the maximum.
void RecordFileReader::scan_record_headers(std::size_t produced) {
  while (scan_pos_ + 8 <= produced) {
    const char* p = frame_.data() + scan_pos_;
    const std::uint32_t length = load_u32(p);
    const std::uint64_t record = frame_first_record_ + scanned_records_;
    if (mask_crc(crc32c(p, 4)) != load_u32(p + 4)) fail_record(record, scan_pos_, "length checksum mismatch");
    if (length > kMaxRecordBytes)
      fail_record(record, scan_pos_, "record claims " + std::to_string(length) + " bytes, more than the " +
                                         std::to_string(kMaxRecordBytes >> 30) + " GiB a record may hold");
    scan_pos_ += 12 + std::size_t{length};
    ++scanned_records_;
  }
}

bool RecordFileReader::next(std::string_view& payload) {
  if (at_end_) return false;
  if (frame_pos_ == frame_.size() && !decode_next_frame()) {
    at_end_ = true;
    return false;
  }
  const char* p = frame_.data() + frame_pos_;
  const std::size_t remaining = frame_.size() - frame_pos_;
  if (remaining < 8) fail_record(records_read_, frame_pos_, "record header cut off at the end of its frame");
  const std::uint32_t length = load_u32(p);
  if (mask_crc(crc32c(p, 4)) != load_u32(p + 4)) fail_record(records_read_, frame_pos_, "length checksum mismatch");
  if (length > kMaxRecordBytes || remaining - 8 < std::size_t{length} + 4)
    fail_record(records_read_, frame_pos_, "record runs past the end of its frame");
  payload = std::string_view(p + 8, length);
  if (mask_crc(crc32c(payload)) != load_u32(p + 8 + length))
    fail_record(records_read_, frame_pos_, "payload checksum mismatch");
  content_hasher_.update(p, 4);
  content_hasher_.update(payload);
  last_record_pos_ = frame_pos_;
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
  const std::uint64_t at = reader.file_size_ > kFooterFrameBytes ? reader.file_size_ - kFooterFrameBytes : 0;
  if (std::fseek(reader.file_, -kFooterFrameBytes, SEEK_END) != 0 ||
      std::fread(tail.data(), 1, tail.size(), reader.file_) != tail.size())
    reader.fail_at(at, "missing end marker: the file (" + std::to_string(reader.file_size_) +
                           " bytes) is truncated or was never completed");
  if (load_u32(tail.data()) != kFooterFrameMagic || load_u32(tail.data() + 4) != kFooterFrameBytes - 8)
    reader.fail_at(at, "missing end marker: the file (" + std::to_string(reader.file_size_) +
                           " bytes) is truncated or was never completed");
  const std::string problem = decode_control_frame(std::string_view(tail).substr(8), kFooterTag, footer);
  if (!problem.empty()) reader.fail_at(at, "bad end marker: " + problem);
  return {reader.header_, footer};
}

}  // namespace explica::formats
