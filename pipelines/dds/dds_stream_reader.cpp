#include "pipelines/dds/dds_stream_reader.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cstring>

#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/termination_signals.hpp"

namespace explica::dds {
namespace {

// After the writer is seen gone, data it sent may still be on its way from Cyclone's receive
// thread into the reader's cache; look once more after this long before declaring records lost.
constexpr auto kGoneGrace = std::chrono::milliseconds(300);

}  // namespace

DdsStreamReader::DdsStreamReader(DdsStreamOptions options)
    : options_(std::move(options)), participant_(options_.domain_id) {
  const dds_entity_t pp = participant_.handle();
  topics_ = create_stream_topics(pp, options_.topic);
  control_reader_ = create_control_reader(pp, topics_.control);
  data_reader_ = create_data_reader(pp, topics_.data);
  checked(dds_set_status_mask(control_reader_, DDS_SUBSCRIPTION_MATCHED_STATUS), "setting the control status mask");
  checked(dds_set_status_mask(data_reader_, DDS_SUBSCRIPTION_MATCHED_STATUS), "setting the data status mask");
  const dds_entity_t control_available = checked(dds_create_readcondition(control_reader_, DDS_ANY_STATE),
                                                 "creating the control read condition");
  const dds_entity_t data_available =
      checked(dds_create_readcondition(data_reader_, DDS_ANY_STATE), "creating the data read condition");

  // Before the header only control samples are taken, so data must not wake that wait.
  header_waitset_ = checked(dds_create_waitset(pp), "creating a waitset");
  checked(dds_waitset_attach(header_waitset_, control_available, 0), "attaching to a waitset");
  checked(dds_waitset_attach(header_waitset_, control_reader_, 0), "attaching to a waitset");
  stream_waitset_ = checked(dds_create_waitset(pp), "creating a waitset");
  checked(dds_waitset_attach(stream_waitset_, control_available, 0), "attaching to a waitset");
  checked(dds_waitset_attach(stream_waitset_, data_available, 0), "attaching to a waitset");
  checked(dds_waitset_attach(stream_waitset_, control_reader_, 0), "attaching to a waitset");
  checked(dds_waitset_attach(stream_waitset_, data_reader_, 0), "attaching to a waitset");
}

DdsStreamReader::~DdsStreamReader() { return_data_loan(); }

void DdsStreamReader::fail(const std::string& what) const {
  throw DdsTransportError(fmt::format("DDS stream '{}' on topic '{}' (domain {}): {}", options_.stream_key(),
                                      options_.topic, options_.domain_id, what));
}

void DdsStreamReader::take_control() {
  void* samples[8] = {};
  dds_sample_info_t infos[8];
  for (;;) {
    const dds_return_t n = dds_take(control_reader_, samples, infos, 8, 8);
    checked(n, "taking control samples");
    if (n == 0) return;
    struct Loan {
      dds_entity_t reader;
      void** samples;
      dds_return_t n;
      ~Loan() { dds_return_loan(reader, samples, n); }
    } loan{control_reader_, samples, n};
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto& sample = *static_cast<const explica_dds_StreamControl*>(samples[i]);
      if (options_.stream_key() != sample.stream) continue;
      if (sample.kind == explica_dds_CONTROL_HEADER) {
        formats::FileHeader header = header_from_sample(sample);
        if (header_ && (header_->record_type != header.record_type || header_->schema_hash != header.schema_hash ||
                        header_->parameters != header.parameters))
          fail(fmt::format("two writers announced different streams ({} and {}) under one name", header_->record_type,
                           header.record_type));
        if (!header_) header_ = std::move(header);
      } else if (sample.kind == explica_dds_CONTROL_END) {
        formats::FileFooter end = end_from_sample(sample);
        if (end_ && (end_->record_count != end.record_count || end_->content_hash != end.content_hash))
          fail(fmt::format("two different end markers ({} records, {} and {} records, {})", end_->record_count,
                           end_->content_hash, end.record_count, end.content_hash));
        if (!end_) end_ = std::move(end);
      }
    }
  }
}

bool DdsStreamReader::writer_gone() {
  dds_subscription_matched_status_t data{}, control{};
  checked(dds_get_subscription_matched_status(data_reader_, &data), "reading the data matched status");
  checked(dds_get_subscription_matched_status(control_reader_, &control), "reading the control matched status");
  data_writer_seen_ = data_writer_seen_ || data.total_count > 0;
  control_writer_seen_ = control_writer_seen_ || control.total_count > 0;
  return (data_writer_seen_ && data.current_count == 0) || (control_writer_seen_ && control.current_count == 0);
}

const formats::FileHeader& DdsStreamReader::header() {
  const auto deadline = std::chrono::steady_clock::now() + options_.discovery_timeout;
  while (!header_) {
    const bool gone = writer_gone();
    take_control();
    if (header_) break;
    if (gone) fail("the writer vanished before publishing its stream header");
    throw_if_terminated();
    if (std::chrono::steady_clock::now() >= deadline)
      fail(fmt::format("no stream header within {} ms; is `explica dds send` running with the same topic, domain "
                       "and CYCLONEDDS_URI?",
                       options_.discovery_timeout.count()));
    checked(dds_waitset_wait(header_waitset_, nullptr, 0, DDS_MSECS(kPollInterval.count())), "waiting for the header");
  }
  return *header_;
}

bool DdsStreamReader::take_data() {
  return_data_loan();
  const dds_return_t n = dds_take(data_reader_, batch_, batch_info_, kBatch, kBatch);
  checked(n, "taking records");
  batch_size_ = static_cast<std::uint32_t>(n);
  batch_pos_ = 0;
  return n > 0;
}

void DdsStreamReader::return_data_loan() {
  if (batch_size_ > 0) dds_return_loan(data_reader_, batch_, static_cast<std::int32_t>(batch_size_));
  batch_size_ = 0;
  batch_pos_ = 0;
  batch_[0] = nullptr;  // the next dds_take lends its own buffers again
}

void DdsStreamReader::deliver(std::string_view payload) {
  const auto length = static_cast<std::uint32_t>(payload.size());  // little-endian host (binary_codec.hpp)
  content_hasher_.update(&length, sizeof length);
  content_hasher_.update(payload);
  payload_bytes_ += payload.size();
  ++next_index_;
}

void DdsStreamReader::verify_end() {
  const std::string received = content_hasher_.hex_digest();
  if (received != end_->content_hash || payload_bytes_ != end_->payload_bytes)
    fail(fmt::format("end marker mismatch: received {} records, {} payload bytes, content {}; the writer's end marker "
                     "says {} records, {} bytes, content {}",
                     next_index_, payload_bytes_, received, end_->record_count, end_->payload_bytes,
                     end_->content_hash));
}

bool DdsStreamReader::next(std::string_view& payload) {
  if (done_) return false;
  const formats::FileHeader& expected = header();
  bool grace_used = false;
  for (;;) {
    if (auto ahead = ahead_.find(next_index_); ahead != ahead_.end()) {
      ahead_payload_ = std::move(ahead->second);
      ahead_.erase(ahead);
      payload = ahead_payload_;
      deliver(payload);
      return true;
    }
    while (batch_pos_ < batch_size_) {
      const std::uint32_t i = batch_pos_++;
      if (!batch_info_[i].valid_data) continue;
      const auto& sample = *static_cast<const explica_dds_RecordSample*>(batch_[i]);
      if (options_.stream_key() != sample.stream) continue;
      if (sample.schema_hash != expected.schema_hash)
        fail(fmt::format("record {} carries schema hash {:016x}, but the stream header announced {} with {:016x}",
                         sample.record_index, sample.schema_hash, expected.record_type, expected.schema_hash));
      if (end_ && sample.record_index >= end_->record_count)
        fail(fmt::format("record {} is beyond the end marker's count of {}", sample.record_index, end_->record_count));
      const std::string_view bytes(reinterpret_cast<const char*>(sample.payload._buffer), sample.payload._length);
      if (sample.record_index < next_index_ || ahead_.contains(sample.record_index)) {
        ++duplicates_;  // history seen again (a restarted writer or reader): idempotent
        continue;
      }
      if (sample.record_index == next_index_) {
        payload = bytes;  // zero copy: the loan is returned on the next call
        deliver(payload);
        return true;
      }
      ahead_.emplace(sample.record_index, std::string(bytes));
    }
    if (complete()) break;
    // Read the writer's presence before taking, so that "gone and nothing left" is certain.
    const bool gone = writer_gone();
    take_control();
    if (complete()) break;
    if (take_data()) continue;
    if (gone) {
      if (!grace_used) {
        grace_used = true;
        dds_sleepfor(DDS_MSECS(kGoneGrace.count()));
        continue;
      }
      if (!end_)
        fail(fmt::format("the writer vanished after {} records without an end marker (killed, or its lease "
                         "expired); the stream is incomplete",
                         next_index_));
      fail(fmt::format("the writer finished with {} records, but only {} arrived in order (joined the stream late?)",
                       end_->record_count, next_index_));
    }
    throw_if_terminated();
    checked(dds_waitset_wait(stream_waitset_, nullptr, 0, DDS_MSECS(kPollInterval.count())), "waiting for records");
  }
  return_data_loan();
  verify_end();
  done_ = true;
  return false;
}

}  // namespace explica::dds
