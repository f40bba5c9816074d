#pragma once
// What names a record stream on DDS and how long its ends wait for each other.
#include <chrono>
#include <cstdint>
#include <string>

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

  const std::string& stream_key() const { return stream.empty() ? topic : stream; }
};

std::string control_topic_name(const std::string& topic);

// Options for `topic` with the defaults a pipeline's processes share through the environment:
// EXPLICA_DDS_DOMAIN (domain id, default 0), EXPLICA_DDS_READERS (readers a writer waits for,
// default 1), EXPLICA_DDS_TIMEOUT (seconds to wait for the other side, default 30).  Throws
// DdsTransportError on a malformed value.
DdsStreamOptions options_from_environment(std::string topic);

// Domain ids Cyclone maps to UDP ports (7400 + 250 * id + ...) without overflowing 65535.
inline constexpr std::uint32_t kMaxDomainId = 230;

}  // namespace explica::dds
