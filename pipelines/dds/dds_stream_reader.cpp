#include "pipelines/dds/dds_stream_reader.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cstdint>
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
    : options_(std::move(options)), participant_(options_.domain_id, options_.participant_properties) {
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
    if (std::chrono::steady_clock::now() >= deadline) {
      dds_subscription_matched_status_t data{}, control{};
      checked(dds_get_subscription_matched_status(data_reader_, &data), "reading the data matched status");
      checked(dds_get_subscription_matched_status(control_reader_, &control), "reading the control matched status");
      // A writer of the single-record layout (RecordSample) shares the control topic's type but
      // not the data topic's, so Cyclone matches it on the control topic only; it then waits
      // for a data reader that never comes and never sends its header.
      if (control.current_count > data.current_count)
        fail(fmt::format("no stream header within {} ms; a writer joined the control topic but not the data topic: "
                         "an explica build of another stream layout (before batched RecordBatch samples)? Build "
                         "both ends from one tree",
                         options_.discovery_timeout.count()));
      fail(fmt::format("no stream header within {} ms; is `explica dds send` running with the same topic, domain "
                       "and CYCLONEDDS_URI?",
                       options_.discovery_timeout.count()));
    }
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
  cursor_ = cursor_end_ = nullptr;
}

bool DdsStreamReader::open_next_batch() {
  const formats::FileHeader& expected = *header_;
  while (batch_pos_ < batch_size_) {
    const std::uint32_t i = batch_pos_++;
    if (!batch_info_[i].valid_data) continue;
    const auto& sample = *static_cast<const explica_dds_RecordBatch*>(batch_[i]);
    if (options_.stream_key() != sample.stream) continue;
    if (sample.schema_hash != expected.schema_hash)
      fail(fmt::format("record {} carries schema hash {:016x}, but the stream header announced {} with {:016x}",
                       sample.first_index, sample.schema_hash, expected.record_type, expected.schema_hash));
    // Exactly record_count frames, nothing after them: checked before any record is delivered.
    const char* const begin = reinterpret_cast<const char*>(sample.records._buffer);
    const char* const end = begin + sample.records._length;
    const char* frame = begin;
    bool well_formed = sample.record_count > 0 && sample.first_index <= UINT64_MAX - sample.record_count;
    for (std::uint32_t k = 0; well_formed && k < sample.record_count; ++k) {
      std::uint32_t length = 0;
      if (end - frame < static_cast<std::ptrdiff_t>(sizeof length)) {
        well_formed = false;
        break;
      }
      std::memcpy(&length, frame, sizeof length);
      frame += sizeof length;
      if (static_cast<std::size_t>(end - frame) < length) well_formed = false;
      else frame += length;
    }
    if (!well_formed || frame != end)
      fail(fmt::format("the batch of {} records from record {} is malformed ({} bytes do not hold exactly that many "
                       "length-prefixed records)",
                       sample.record_count, sample.first_index, sample.records._length));
    const std::uint64_t last = sample.first_index + sample.record_count - 1;
    if (end_ && last >= end_->record_count)
      fail(fmt::format("record {} is beyond the end marker's count of {}", last, end_->record_count));
    if (last < next_index_) {  // a whole batch seen again (a restarted writer or reader): idempotent
      duplicates_ += sample.record_count;
      continue;
    }
    cursor_ = begin;
    cursor_end_ = end;
    cursor_index_ = sample.first_index;
    return true;
  }
  return false;
}

bool DdsStreamReader::next_from_batch(std::string_view& payload) {
  while (cursor_ != cursor_end_) {
    std::uint32_t length = 0;  // little-endian host (binary_codec.hpp); bounds checked by open_next_batch
    std::memcpy(&length, cursor_, sizeof length);
    const std::string_view bytes(cursor_ + sizeof length, length);
    cursor_ += sizeof length + length;
    const std::uint64_t index = cursor_index_++;
    if (index < next_index_ || ahead_.contains(index)) {
      ++duplicates_;  // history seen again (a restarted writer or reader): idempotent
      continue;
    }
    if (index == next_index_) {
      payload = bytes;  // zero copy: the loan is returned on a later take
      deliver(payload);
      return true;
    }
    ahead_.emplace(index, std::string(bytes));
  }
  return false;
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
  header();
  bool grace_used = false;
  for (;;) {
    if (auto ahead = ahead_.find(next_index_); ahead != ahead_.end()) {
      ahead_payload_ = std::move(ahead->second);
      ahead_.erase(ahead);
      payload = ahead_payload_;
      deliver(payload);
      return true;
    }
    if (next_from_batch(payload)) return true;
    if (open_next_batch()) continue;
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
