#pragma once
// DDS topics as stage I/O: DdsRecordSink<R> and DdsRecordSource<R> implement
// formats::RecordSink<R> / formats::RecordSource<R>, so any stage runs over DDS unchanged.
// Each record's payload is its binary codec bytes (the same bytes a record file stores); the
// writer packs consecutive records into batched samples (DdsStreamOptions::batch_bytes,
// batch_latency), and the header and end marker travel on the stream's control topic.
//
//   DdsRecordSource<Problem> problems({.topic = "problems", .domain_id = 7});
//   DdsRecordSink<Plan> plans({.topic = "plans", .domain_id = 7, .readers = 1}, params_json);
//   solve_stage(problems, plans, parameters);   // plans.close() publishes the end marker
#include <fmt/core.h>

#include <string>

#include "formats/binary_codec.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/record_stream.hpp"
#include "formats/schema.hpp"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/dds_stream_reader.hpp"
#include "pipelines/dds/dds_stream_writer.hpp"

namespace explica::dds {

// Throws unless `header` announces records of type R in the schema this build knows.
template <formats::RecordType R>
void check_stream_header(const formats::FileHeader& header, const DdsStreamOptions& options) {
  if (header.record_type != R::type_name || header.schema_version != R::schema_version ||
      header.schema_hash != formats::schema_hash<R>())
    throw DdsTransportError(fmt::format(
        "DDS topic '{}': the stream carries {} (schema version {}, hash {:016x}); this reader expects {} (version {}, "
        "hash {:016x})",
        options.topic, header.record_type, header.schema_version, header.schema_hash, R::type_name, R::schema_version,
        formats::schema_hash<R>()));
}

template <formats::RecordType R>
class DdsRecordSink final : public formats::RecordSink<R> {
 public:
  // Blocks until options.readers readers matched (see DdsStreamWriter).
  DdsRecordSink(DdsStreamOptions options, std::string parameters_json)
      : writer_(std::move(options), formats::header_for<R>(std::move(parameters_json))) {}
  void put(const R& record) override {
    formats::encode_record(record, buffer_);
    writer_.write(buffer_);
  }
  // Returns once every reader acknowledged every record and the end marker.
  void close() override { end_ = writer_.finish(); }
  const formats::FileFooter& end() const { return end_; }

 private:
  DdsStreamWriter writer_;
  std::string buffer_;
  formats::FileFooter end_;
};

template <formats::RecordType R>
class DdsRecordSource final : public formats::RecordSource<R> {
 public:
  // Waits for the stream header (options.discovery_timeout) and checks its type and schema.
  explicit DdsRecordSource(DdsStreamOptions options) : reader_(std::move(options)) {
    check_stream_header<R>(reader_.header(), reader_.options());
  }
  bool next(R& record) override {
    std::string_view payload;
    if (!reader_.next(payload)) return false;
    try {
      formats::decode_record(payload, record);
    } catch (const formats::DecodeError& e) {
      throw DdsTransportError(fmt::format("DDS topic '{}': record {} does not decode as {}: {}", reader_.options().topic,
                                          reader_.records_delivered() - 1, R::type_name, e.what()));
    }
    return true;
  }
  const formats::FileHeader& header() { return reader_.header(); }
  // Only after next() returned false.
  const formats::FileFooter& end() const { return reader_.end(); }
  std::uint64_t duplicates_dropped() const { return reader_.duplicates_dropped(); }

 private:
  DdsStreamReader reader_;
};

}  // namespace explica::dds
