#include "pipelines/dds/dds_stream_writer.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/termination_signals.hpp"

namespace explica::dds {
namespace {

using Clock = std::chrono::steady_clock;

std::uint32_t current_matches(dds_entity_t writer) {
  dds_publication_matched_status_t status{};
  checked(dds_get_publication_matched_status(writer, &status), "reading the publication matched status");
  return status.current_count;
}

// Checking the matched readers takes a lock inside Cyclone; once per this many records is
// often enough to notice a vanished reader within a lease.
constexpr std::uint64_t kReaderCheckInterval = 1024;

// The batch buffer is reserved up to this much at once; larger batch limits grow it as needed.
constexpr std::size_t kMaxReserve = std::size_t{1} << 20;

}  // namespace

DdsStreamWriter::DdsStreamWriter(DdsStreamOptions options, formats::FileHeader header)
    : options_(std::move(options)), header_(std::move(header)), participant_(options_.domain_id, options_.participant_properties) {
  check_batch_options(options_);
  topics_ = create_stream_topics(participant_.handle(), options_.topic);
  control_writer_ = create_control_writer(participant_.handle(), topics_.control);
  data_writer_ = create_data_writer(participant_.handle(), topics_.data);
  wait_for_readers();
  readers_ = matched_reader_names();
  publish_control(control_writer_, header_sample(options_.stream_key(), header_), options_.ack_timeout,
                  "the stream header");
  batch_.reserve(std::min<std::size_t>(options_.batch_bytes, kMaxReserve));
  // Last: a constructor that throws must not leave a joinable thread behind.
  if (options_.batch_latency.count() > 0) flusher_ = std::thread([this] { flush_on_latency(); });
}

// The participant deletes every entity; the unsent batch is dropped (no end marker follows).
DdsStreamWriter::~DdsStreamWriter() { stop_flusher(); }

std::uint32_t DdsStreamWriter::matched_readers() const {
  return std::min(current_matches(data_writer_), current_matches(control_writer_));
}

std::uint64_t DdsStreamWriter::records_written() const {
  const std::lock_guard lock(mutex_);
  return end_.record_count;
}

std::uint64_t DdsStreamWriter::batches_sent() const {
  const std::lock_guard lock(mutex_);
  return batches_sent_;
}

void DdsStreamWriter::wait_for_readers() {
  if (options_.readers == 0) return;
  const auto deadline = Clock::now() + options_.discovery_timeout;
  while (matched_readers() < options_.readers) {
    throw_if_terminated();
    if (Clock::now() >= deadline) {
      const std::uint32_t data = current_matches(data_writer_), control = current_matches(control_writer_);
      // A reader of the single-record layout (RecordSample) has the same control topic type but
      // another data type, so Cyclone matches it on the control topic only.
      const std::string hint =
          control > data ? fmt::format("; {} reader(s) joined the control topic but not the data topic: an explica "
                                       "build of another stream layout (before batched RecordBatch samples)? "
                                       "Build both ends from one tree",
                                       control - data)
                         : "; is `explica dds receive` running with the same topic, domain and CYCLONEDDS_URI?";
      throw DdsTransportError(fmt::format("DDS topic '{}' (domain {}): {} of {} readers matched within {} ms{}",
                                          options_.topic, options_.domain_id, std::min(data, control), options_.readers,
                                          options_.discovery_timeout.count(), hint));
    }
    dds_sleepfor(DDS_MSECS(10));
  }
}

std::map<dds_instance_handle_t, std::string> DdsStreamWriter::matched_reader_names() const {
  std::map<dds_instance_handle_t, std::string> names;
  dds_instance_handle_t handles[256];
  const dds_return_t n = dds_get_matched_subscriptions(data_writer_, handles, 256);
  if (n < 0) return names;
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 256); ++i) {
    std::string name = "a reader of another process";
    if (dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(data_writer_, handles[i])) {
      void* value = nullptr;
      size_t size = 0;
      if (e->qos && dds_qget_userdata(e->qos, &value, &size) && value && size > 0)
        name = std::string(static_cast<const char*>(value), size);
      dds_free(value);
      dds_builtintopic_free_endpoint(e);
    }
    names[handles[i]] = name;
  }
  return names;
}

std::vector<std::string> DdsStreamWriter::lost_readers() const {
  const std::lock_guard lock(mutex_);
  return lost_;
}

// A lost reader costs only its own stream: it is named, and the others go on.  Only when no
// reader is left is the stream failed.
void DdsStreamWriter::check_readers_present(const char* when) {
  const auto now = matched_reader_names();
  for (auto it = readers_.begin(); it != readers_.end();) {
    if (now.count(it->first)) {
      ++it;
      continue;
    }
    fmt::print(stderr,
               "DDS topic '{}': lost the reader on {} {} after {} records (killed, or its lease expired); its "
               "stream is incomplete, the other {} reader(s) go on\n",
               options_.topic, it->second, when, end_.record_count, now.size());
    lost_.push_back(it->second);
    it = readers_.erase(it);
  }
  if (matched_readers() == 0 && options_.readers > 0)
    throw DdsTransportError(fmt::format("DDS topic '{}': a reader vanished {} and none is left (after {} records{}); "
                                        "the stream is incomplete",
                                        options_.topic, when, end_.record_count,
                                        lost_.empty() ? std::string() : "; lost the reader on " + lost_.back()));
}

void DdsStreamWriter::rethrow_flush_error_locked() {
  if (flush_error_) std::rethrow_exception(flush_error_);
}

void DdsStreamWriter::send_batch_locked() {
  if (batch_records_ == 0) return;
  explica_dds_RecordBatch sample{};
  sample.stream = const_cast<char*>(options_.stream_key().c_str());
  sample.first_index = batch_first_;
  sample.schema_hash = header_.schema_hash;
  sample.record_count = batch_records_;
  sample.records._buffer = reinterpret_cast<std::uint8_t*>(batch_.data());
  sample.records._length = static_cast<std::uint32_t>(batch_.size());
  sample.records._maximum = sample.records._length;
  sample.records._release = false;
  for (;;) {
    const dds_return_t rc = dds_write(data_writer_, &sample);
    if (rc == DDS_RETCODE_OK) break;
    if (rc != DDS_RETCODE_TIMEOUT)
      checked(rc, fmt::format("writing records {}..{}", batch_first_, batch_first_ + batch_records_ - 1));
    // The history cache stayed full for the blocking time: readers are slow, or gone.
    throw_if_terminated();
    check_readers_present("mid-stream");
  }
  // The frames are exactly what the content hash covers: (u32 LE length, payload) per record.
  content_hasher_.update(batch_);
  batch_.clear();
  batch_records_ = 0;
  ++batches_sent_;
}

void DdsStreamWriter::write(std::string_view payload) {
  if (payload.size() > formats::kMaxRecordBytes)
    throw DdsTransportError(fmt::format("DDS topic '{}': record {} has {} bytes, more than a record may have",
                                        options_.topic, records_written(), payload.size()));
  std::unique_lock lock(mutex_);
  if (finished_) throw DdsTransportError("DDS topic '" + options_.topic + "': write after finish");
  rethrow_flush_error_locked();
  const std::size_t frame = sizeof(std::uint32_t) + payload.size();
  if (batch_records_ > 0 && batch_.size() + frame > options_.batch_bytes) send_batch_locked();
  if (batch_records_ == 0) {
    batch_first_ = end_.record_count;
    if (flusher_.joinable()) {
      batch_started_ = Clock::now();
      if (flusher_idle_) {
        flusher_idle_ = false;
        wake_.notify_one();
      }
    }
  }
  const auto length = static_cast<std::uint32_t>(payload.size());  // little-endian host (binary_codec.hpp)
  char length_bytes[sizeof length];
  std::memcpy(length_bytes, &length, sizeof length);
  batch_.append(length_bytes, sizeof length);
  batch_.append(payload);
  ++batch_records_;
  ++end_.record_count;
  end_.payload_bytes += payload.size();
  // A record larger than the limit leaves at once, alone; without a latency, every record does.
  if (batch_.size() >= options_.batch_bytes || options_.batch_latency.count() == 0) send_batch_locked();
  throw_if_terminated();
  if (end_.record_count % kReaderCheckInterval == 0) check_readers_present("mid-stream");
}

void DdsStreamWriter::flush_on_latency() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (batch_records_ == 0 || flush_error_) {
      flusher_idle_ = true;
      wake_.wait(lock);
      continue;
    }
    const auto due = batch_started_ + options_.batch_latency;
    if (Clock::now() < due) {
      wake_.wait_until(lock, due);
      continue;
    }
    try {
      send_batch_locked();
    } catch (...) {
      flush_error_ = std::current_exception();
    }
  }
}

void DdsStreamWriter::stop_flusher() {
  if (!flusher_.joinable()) return;
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  flusher_.join();
}

formats::FileFooter DdsStreamWriter::finish() {
  {
    const std::lock_guard lock(mutex_);
    if (finished_) return end_;
    rethrow_flush_error_locked();
    send_batch_locked();  // the end of the stream does not wait for the latency
  }
  stop_flusher();
  wait_for_acks(data_writer_, options_.ack_timeout, fmt::format("{} records", end_.record_count));
  // A reader that vanished no longer holds up the acknowledgements, so check for it.
  check_readers_present("before the end marker");
  end_.content_hash = content_hasher_.hex_digest();
  publish_control(control_writer_, end_sample(options_.stream_key(), end_), options_.ack_timeout, "the end marker");
  finished_ = true;
  return end_;
}

}  // namespace explica::dds
