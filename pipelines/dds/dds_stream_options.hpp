#pragma once
// What names a record stream on DDS, how long its ends wait for each other, and how its writer
// batches records into DDS samples.
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace explica::dds {

struct DdsStreamOptions {
  std::string topic;         // the bulk data topic; its control topic is control_topic_name(topic)
  std::string stream;        // the instance key (stream or shard) on the topic; empty = the topic name
  std::uint32_t domain_id = 0;
  std::uint32_t readers = 1;  // writer: matched readers to wait for before the first record
  // Writer: how long to wait for `readers`; reader: how long to wait for the stream header.
  std::chrono::milliseconds discovery_timeout{30'000};
  // Writer: how long close() waits for every reader to acknowledge every record.
  std::chrono::milliseconds ack_timeout{60'000};
  // Writer: records are sent in batches (one RecordBatch sample each) of at most this many
  // bytes of frames (4 + payload bytes per record); a larger record is a batch of its own.
  // 64 KiB: ~60 records of 1 KiB or ~600 of 100 bytes per sample, enough that Cyclone's
  // per-sample cost no longer dominates; 8-64 KiB measured within noise of each other
  // (tests/bench/dds_bench.cpp --batch-bytes).
  std::uint32_t batch_bytes = 64 * 1024;
  // Writer: no record waits longer than this in an unsent batch (a background flush sends it),
  // so a slow producer's records still flow; finish() sends the last batch at once.  Zero
  // sends every record as it is written (a batch of one).
  std::chrono::microseconds batch_latency{5'000};
  // Extra participant QoS properties of this stream's participant, after the process-wide ones
  // (dds_topics.hpp: set_process_participant_properties); e.g. a benchmark's DDS Security.
  std::vector<std::pair<std::string, std::string>> participant_properties;

  const std::string& stream_key() const { return stream.empty() ? topic : stream; }
};

std::string control_topic_name(const std::string& topic);

// Options for `topic` with the defaults a pipeline's processes share through the environment:
// EXPLICA_DDS_DOMAIN (domain id, default 0), EXPLICA_DDS_READERS (readers a writer waits for,
// default 1), EXPLICA_DDS_TIMEOUT (seconds to wait for the other side, default 30),
// EXPLICA_DDS_BATCH_BYTES (bytes per batch, default 65536, at least 1) and
// EXPLICA_DDS_BATCH_LATENCY_MS (milliseconds a record may wait in a batch, default 5, 0 = no
// batching).  Throws DdsTransportError on a malformed value.
DdsStreamOptions options_from_environment(std::string topic);

// Domain ids Cyclone maps to UDP ports (7400 + 250 * id + ...) without overflowing 65535.
inline constexpr std::uint32_t kMaxDomainId = 230;

// Bounds of the batching options (a batch is one DDS sample; a sample's sequence is u32-sized).
inline constexpr std::uint32_t kMaxBatchBytes = 64u << 20;
inline constexpr std::chrono::microseconds kMaxBatchLatency{10'000'000};

// Throws DdsTransportError unless batch_bytes is in 1..kMaxBatchBytes and batch_latency in
// 0..kMaxBatchLatency.
void check_batch_options(const DdsStreamOptions& options);

}  // namespace explica::dds
