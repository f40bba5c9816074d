#pragma once
// Receives one stream of encoded records from a DDS topic and hands them out in record order,
// exactly once, verified: records arrive in batches (RecordBatch samples, see
// formats/dds/record_stream_topics.idl) and are reordered by record index, not by batch
// (dds_take groups samples by instance, and a restarted writer repeats history, possibly cut
// into other batches), duplicate records are dropped, every batch must be well formed and
// carry the header's schema hash, and the end marker's count and content hash must match
// what was delivered.  A writer that vanishes before its end marker, or leaves records
// missing, is an error (DdsTransportError), never a silent partial stream.  Untyped, so that
// `explica dds receive` can store payloads unchanged; DdsRecordSource<R> is the typed face.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "formats/content_hash.hpp"
#include "formats/record_file_format.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/dds/dds_topics.hpp"

namespace explica::dds {

class DdsStreamReader {
 public:
  // Joins the topics at once, so a writer waiting for its readers can start.
  explicit DdsStreamReader(DdsStreamOptions options);
  ~DdsStreamReader();
  DdsStreamReader(const DdsStreamReader&) = delete;
  DdsStreamReader& operator=(const DdsStreamReader&) = delete;

  // The stream's header; waits for it up to options.discovery_timeout.
  const formats::FileHeader& header();
  // The next record's payload, valid until the next call; false at the verified end.
  bool next(std::string_view& payload);
  // Only after next() returned false.
  const formats::FileFooter& end() const { return *end_; }

  std::uint64_t records_delivered() const { return next_index_; }
  // Records (not batches) seen again and dropped.
  std::uint64_t duplicates_dropped() const { return duplicates_; }
  const DdsStreamOptions& options() const { return options_; }

 private:
  static constexpr std::uint32_t kBatch = 256;  // samples (batches) per dds_take

  void take_control();
  bool take_data();
  void return_data_loan();
  bool open_next_batch();                   // points the cursor at the next taken batch
  bool next_from_batch(std::string_view& payload);
  bool writer_gone();
  bool complete() const { return end_ && next_index_ == end_->record_count; }
  void deliver(std::string_view payload);
  void verify_end();
  [[noreturn]] void fail(const std::string& what) const;

  DdsStreamOptions options_;
  Participant participant_;
  StreamTopics topics_;
  dds_entity_t data_reader_ = 0;
  dds_entity_t control_reader_ = 0;
  dds_entity_t header_waitset_ = 0;
  dds_entity_t stream_waitset_ = 0;

  std::optional<formats::FileHeader> header_;
  std::optional<formats::FileFooter> end_;

  void* batch_[kBatch] = {};
  dds_sample_info_t batch_info_[kBatch] = {};
  std::uint32_t batch_size_ = 0;
  std::uint32_t batch_pos_ = 0;
  // The frames of the batch being read: the next one starts at cursor_ and is record cursor_index_.
  const char* cursor_ = nullptr;
  const char* cursor_end_ = nullptr;
  std::uint64_t cursor_index_ = 0;

  std::map<std::uint64_t, std::string> ahead_;  // records that arrived before their predecessors
  std::string ahead_payload_;                   // the delivered record, when it came from ahead_
  std::uint64_t next_index_ = 0;
  std::uint64_t payload_bytes_ = 0;
  std::uint64_t duplicates_ = 0;
  formats::ContentHasher content_hasher_;
  bool data_writer_seen_ = false;
  bool control_writer_seen_ = false;
  bool done_ = false;
};

}  // namespace explica::dds
