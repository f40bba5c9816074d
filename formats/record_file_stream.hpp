#pragma once
// Typed record files: the file implementation of RecordSource and RecordSink.
#include <filesystem>
#include <string>

#include "formats/binary_codec.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/record_file_writer.hpp"
#include "formats/record_stream.hpp"
#include "formats/schema.hpp"

namespace explica::formats {

std::string writer_version();

template <RecordType R>
FileHeader header_for(std::string parameters_json) {
  FileHeader header;
  header.record_type = std::string(R::type_name);
  header.schema_version = R::schema_version;
  header.schema_hash = schema_hash<R>();
  header.schema_text = schema_text<R>();
  header.writer_version = writer_version();
  header.parameters = std::move(parameters_json);
  return header;
}

// Throws RecordFileError unless the file holds records of type R in the schema this build knows.
void check_header_matches(const RecordFileReader& reader, std::string_view type_name, std::uint32_t version,
                          std::uint64_t hash);

template <RecordType R>
class RecordFileSource final : public RecordSource<R> {
 public:
  explicit RecordFileSource(const std::filesystem::path& path) : reader_(path) {
    check_header_matches(reader_, R::type_name, R::schema_version, schema_hash<R>());
  }
  bool next(R& record) override {
    std::string_view payload;
    if (!reader_.next(payload)) return false;
    try {
      decode_record(payload, record);
    } catch (const DecodeError& e) {
      reader_.fail(std::string("does not decode as ") + std::string(R::type_name) + ": " + e.what());
    }
    return true;
  }
  const FileHeader& header() const { return reader_.header(); }
  const FileFooter& footer() const { return reader_.footer(); }

 private:
  RecordFileReader reader_;
};

template <RecordType R>
class RecordFileSink final : public RecordSink<R> {
 public:
  RecordFileSink(const std::filesystem::path& path, std::string parameters_json,
                 RecordFileWriterOptions options = {})
      : writer_(path, header_for<R>(std::move(parameters_json)), options) {}
  void put(const R& record) override {
    encode_record(record, buffer_);
    writer_.append(buffer_);
  }
  void close() override { footer_ = writer_.commit(); }
  const FileFooter& footer() const { return footer_; }

 private:
  RecordFileWriter writer_;
  std::string buffer_;
  FileFooter footer_;
};

}  // namespace explica::formats
