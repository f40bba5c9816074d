#include "pipelines/dds/dds_stream_writer.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/termination_signals.hpp"

namespace explica::dds {
namespace {

std::uint32_t current_matches(dds_entity_t writer) {
  dds_publication_matched_status_t status{};
  checked(dds_get_publication_matched_status(writer, &status), "reading the publication matched status");
  return status.current_count;
}

// Checking the matched readers takes a lock inside Cyclone; once per this many records is
// often enough to notice a vanished reader within a lease.
constexpr std::uint64_t kReaderCheckInterval = 1024;

}  // namespace

DdsStreamWriter::DdsStreamWriter(DdsStreamOptions options, formats::FileHeader header)
    : options_(std::move(options)), header_(std::move(header)), participant_(options_.domain_id) {
  topics_ = create_stream_topics(participant_.handle(), options_.topic);
  control_writer_ = create_control_writer(participant_.handle(), topics_.control);
  data_writer_ = create_data_writer(participant_.handle(), topics_.data);
  wait_for_readers();
  publish_control(control_writer_, header_sample(options_.stream_key(), header_), options_.ack_timeout,
                  "the stream header");
}

DdsStreamWriter::~DdsStreamWriter() = default;  // the participant deletes every entity

std::uint32_t DdsStreamWriter::matched_readers() const {
  return std::min(current_matches(data_writer_), current_matches(control_writer_));
}

void DdsStreamWriter::wait_for_readers() {
  if (options_.readers == 0) return;
  const auto deadline = std::chrono::steady_clock::now() + options_.discovery_timeout;
  while (matched_readers() < options_.readers) {
    throw_if_terminated();
    if (std::chrono::steady_clock::now() >= deadline)
      throw DdsTransportError(fmt::format(
          "DDS topic '{}' (domain {}): {} of {} readers matched within {} ms; is `explica dds receive` running "
          "with the same topic, domain and CYCLONEDDS_URI?",
          options_.topic, options_.domain_id, matched_readers(), options_.readers, options_.discovery_timeout.count()));
    dds_sleepfor(DDS_MSECS(10));
  }
}

void DdsStreamWriter::check_readers_present(const char* when) const {
  const std::uint32_t present = matched_readers();
  if (present < options_.readers)
    throw DdsTransportError(fmt::format("DDS topic '{}': a reader vanished {} ({} of {} left after {} records); "
                                        "the stream is incomplete for it",
                                        options_.topic, when, present, options_.readers, end_.record_count));
}

void DdsStreamWriter::write(std::string_view payload) {
  if (finished_) throw DdsTransportError("DDS topic '" + options_.topic + "': write after finish");
  if (payload.size() > formats::kMaxRecordBytes)
    throw DdsTransportError(fmt::format("DDS topic '{}': record {} has {} bytes, more than a record may have",
                                        options_.topic, end_.record_count, payload.size()));
  explica_dds_RecordSample sample{};
  sample.stream = const_cast<char*>(options_.stream_key().c_str());
  sample.record_index = end_.record_count;
  sample.schema_hash = header_.schema_hash;
  sample.payload._buffer = reinterpret_cast<std::uint8_t*>(const_cast<char*>(payload.data()));
  sample.payload._length = static_cast<std::uint32_t>(payload.size());
  sample.payload._maximum = sample.payload._length;
  sample.payload._release = false;
  for (;;) {
    const dds_return_t rc = dds_write(data_writer_, &sample);
    if (rc == DDS_RETCODE_OK) break;
    if (rc != DDS_RETCODE_TIMEOUT) checked(rc, fmt::format("writing record {}", end_.record_count));
    // The history cache stayed full for the blocking time: readers are slow, or gone.
    throw_if_terminated();
    check_readers_present("mid-stream");
  }
  throw_if_terminated();
  const auto length = static_cast<std::uint32_t>(payload.size());  // little-endian host (binary_codec.hpp)
  content_hasher_.update(&length, sizeof length);
  content_hasher_.update(payload);
  ++end_.record_count;
  end_.payload_bytes += payload.size();
  if (end_.record_count % kReaderCheckInterval == 0) check_readers_present("mid-stream");
}

formats::FileFooter DdsStreamWriter::finish() {
  if (finished_) return end_;
  wait_for_acks(data_writer_, options_.ack_timeout, fmt::format("{} records", end_.record_count));
  // A reader that vanished no longer holds up the acknowledgements, so check for it.
  check_readers_present("before the end marker");
  end_.content_hash = content_hasher_.hex_digest();
  publish_control(control_writer_, end_sample(options_.stream_key(), end_), options_.ack_timeout, "the end marker");
  finished_ = true;
  return end_;
}

}  // namespace explica::dds
