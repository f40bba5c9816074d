#include "pipelines/dds/dds_stream_options.hpp"

#include <fmt/core.h>

#include <charconv>
#include <cstdlib>
#include <string_view>

#include "pipelines/dds/dds_error.hpp"

namespace explica::dds {
namespace {

template <class T>
T environment_value(const char* name, T fallback) {
  const char* text = std::getenv(name);
  if (!text || !*text) return fallback;
  const std::string_view view(text);
  T value{};
  const auto [end, error] = std::from_chars(view.data(), view.data() + view.size(), value);
  if (error != std::errc() || end != view.data() + view.size())
    throw DdsTransportError(fmt::format("environment variable {}='{}' is not a number", name, text));
  return value;
}

}  // namespace

DdsStreamOptions options_from_environment(std::string topic) {
  DdsStreamOptions options;
  options.topic = std::move(topic);
  options.domain_id = environment_value<std::uint32_t>("EXPLICA_DDS_DOMAIN", 0);
  if (options.domain_id > kMaxDomainId)
    throw DdsTransportError(fmt::format("EXPLICA_DDS_DOMAIN={} is out of range 0..{}", options.domain_id, kMaxDomainId));
  options.readers = environment_value<std::uint32_t>("EXPLICA_DDS_READERS", 1);
  const double seconds = environment_value<double>("EXPLICA_DDS_TIMEOUT", 30.0);
  if (!(seconds > 0)) throw DdsTransportError("EXPLICA_DDS_TIMEOUT must be a positive number of seconds");
  options.discovery_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000));
  options.ack_timeout = std::max(options.ack_timeout, options.discovery_timeout);
  options.batch_bytes = environment_value<std::uint32_t>("EXPLICA_DDS_BATCH_BYTES", options.batch_bytes);
  const double latency_ms = environment_value<double>(
      "EXPLICA_DDS_BATCH_LATENCY_MS", static_cast<double>(options.batch_latency.count()) / 1000.0);
  if (!(latency_ms >= 0) || latency_ms > static_cast<double>(kMaxBatchLatency.count()) / 1000.0)
    throw DdsTransportError(fmt::format("EXPLICA_DDS_BATCH_LATENCY_MS must be 0..{} milliseconds",
                                        kMaxBatchLatency.count() / 1000));
  options.batch_latency = std::chrono::microseconds(static_cast<std::int64_t>(latency_ms * 1000));
  check_batch_options(options);
  return options;
}

void check_batch_options(const DdsStreamOptions& options) {
  if (options.batch_bytes < 1 || options.batch_bytes > kMaxBatchBytes)
    throw DdsTransportError(fmt::format("DDS batch size {} bytes is out of range 1..{}", options.batch_bytes,
                                        kMaxBatchBytes));
  if (options.batch_latency.count() < 0 || options.batch_latency > kMaxBatchLatency)
    throw DdsTransportError(fmt::format("DDS batch latency {} us is out of range 0..{} us",
                                        options.batch_latency.count(), kMaxBatchLatency.count()));
}

}  // namespace explica::dds
