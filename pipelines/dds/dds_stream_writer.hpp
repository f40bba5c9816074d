#pragma once
// Publishes one stream of encoded records (payload bytes of formats/binary_codec.hpp) on a DDS
// topic: the header on the control topic, then the records in batches (RecordBatch samples:
// consecutive records numbered from 0, bounded by options.batch_bytes and by
// options.batch_latency), then the end marker (count + content hash, computed as
// formats::RecordFileWriter computes it).  Untyped, so that `explica dds send` can forward a
// record file's payloads unchanged; DdsRecordSink<R> (dds_record_stream.hpp) is the typed face.
//
// A background thread sends a batch whose first record has waited batch_latency, so a slow
// producer's records are not held back by the ones it has not made yet.  write() and that
// thread share one lock, so batches leave in record order; an error the thread meets (a reader
// vanished, a signal) is thrown by the next write() or finish().
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <map>
#include <vector>

#include "formats/content_hash.hpp"
#include "formats/record_file_format.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/dds/dds_topics.hpp"

namespace explica::dds {

class DdsStreamWriter {
 public:
  // Blocks until options.readers readers have matched both topics (or throws after
  // options.discovery_timeout): the data topic is volatile, so a reader that joined later
  // would miss records.  Then publishes the header.
  DdsStreamWriter(DdsStreamOptions options, formats::FileHeader header);
  // Without finish(), no end marker is sent (nor the unsent batch) and readers fail instead
  // of accepting a prefix.
  ~DdsStreamWriter();
  DdsStreamWriter(const DdsStreamWriter&) = delete;
  DdsStreamWriter& operator=(const DdsStreamWriter&) = delete;

  // Adds the record to the current batch, sending the batch when it is full.  Blocks while
  // the writer's history cache is full (flow control); throws if every reader vanished or a
  // termination signal arrived.  A reader that vanishes while others remain costs only its own
  // stream: the writer names it on stderr (host, pid) and goes on with the others.
  void write(std::string_view payload);
  // Sends the last batch, waits until every reader acknowledged every record, publishes the
  // end marker and waits for its acknowledgement too, so that no data is lost when the
  // process exits.
  formats::FileFooter finish();

  std::uint64_t records_written() const;
  std::uint64_t batches_sent() const;
  std::uint32_t matched_readers() const;
  // Readers lost mid-stream ("host H, pid P" each), in the order they were noticed.
  std::vector<std::string> lost_readers() const;
  const DdsStreamOptions& options() const { return options_; }

 private:
  void wait_for_readers();
  void check_readers_present(const char* when);
  std::map<dds_instance_handle_t, std::string> matched_reader_names() const;
  void send_batch_locked();  // mutex_ held
  void flush_on_latency();   // the background thread
  void stop_flusher();
  void rethrow_flush_error_locked();

  DdsStreamOptions options_;
  formats::FileHeader header_;
  Participant participant_;
  StreamTopics topics_;
  dds_entity_t data_writer_ = 0;
  dds_entity_t control_writer_ = 0;

  mutable std::mutex mutex_;       // everything below, and every dds_write of data
  std::condition_variable wake_;   // the flusher: a batch started, or stop
  std::string batch_;              // frames of the unsent records
  std::uint32_t batch_records_ = 0;
  std::uint64_t batch_first_ = 0;  // record index of batch_'s first record
  std::chrono::steady_clock::time_point batch_started_;
  std::uint64_t batches_sent_ = 0;
  bool flusher_idle_ = false;      // the flusher waits for a batch to start
  bool stopping_ = false;
  std::exception_ptr flush_error_;
  std::thread flusher_;

  std::map<dds_instance_handle_t, std::string> readers_;  // matched data readers -> "host H, pid P"
  std::vector<std::string> lost_;
  formats::ContentHasher content_hasher_;
  formats::FileFooter end_;
  bool finished_ = false;
};

}  // namespace explica::dds
