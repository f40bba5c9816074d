#pragma once
// Publishes one stream of encoded records (payload bytes of formats/binary_codec.hpp) on a DDS
// topic: the header on the control topic, then every record as a RecordSample numbered from 0,
// then the end marker (count + content hash, computed as formats::RecordFileWriter computes
// it).  Untyped, so that `explica dds send` can forward a record file's payloads unchanged;
// DdsRecordSink<R> (dds_record_stream.hpp) is the typed face.
#include <cstdint>
#include <string>
#include <string_view>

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
  // Without finish(), no end marker is sent and readers fail instead of accepting a prefix.
  ~DdsStreamWriter();
  DdsStreamWriter(const DdsStreamWriter&) = delete;
  DdsStreamWriter& operator=(const DdsStreamWriter&) = delete;

  // Blocks while the writer's history cache is full (flow control); throws if a reader it
  // waited for vanished or a termination signal arrived.
  void write(std::string_view payload);
  // Waits until every reader acknowledged every record, publishes the end marker and waits
  // for its acknowledgement too, so that no data is lost when the process exits.
  formats::FileFooter finish();

  std::uint64_t records_written() const { return end_.record_count; }
  std::uint32_t matched_readers() const;
  const DdsStreamOptions& options() const { return options_; }

 private:
  void wait_for_readers();
  void check_readers_present(const char* when) const;

  DdsStreamOptions options_;
  formats::FileHeader header_;
  Participant participant_;
  StreamTopics topics_;
  dds_entity_t data_writer_ = 0;
  dds_entity_t control_writer_ = 0;
  formats::ContentHasher content_hasher_;
  formats::FileFooter end_;
  bool finished_ = false;
};

}  // namespace explica::dds
