// dds:// endpoints of `explica stage`: dds://TOPIC[?domain=N&readers=N&stream=KEY&timeout=SECONDS].
// Without `domain`, EXPLICA_DDS_DOMAIN (or 0) is used, so every process of one distributed
// pipeline can be pointed at one domain from its environment.
#include <chrono>
#include <cstdlib>

#include "formats/records.hpp"
#include "pipelines/dds/dds_record_stream.hpp"
#include "pipelines/endpoints/endpoint.hpp"
#include "stages/select.hpp"

namespace explica::pipelines {
namespace {

dds::DdsStreamOptions parse_options(const std::string& location) {
  dds::DdsStreamOptions options;
  const auto question = location.find('?');
  options.topic = location.substr(0, question);
  if (const char* domain = std::getenv("EXPLICA_DDS_DOMAIN")) options.domain_id = static_cast<std::uint32_t>(std::stoul(domain));
  if (question == std::string::npos) return options;
  std::string query = location.substr(question + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string pair = query.substr(0, amp);
    query = amp == std::string::npos ? "" : query.substr(amp + 1);
    const auto eq = pair.find('=');
    if (eq == std::string::npos) throw cli::InputError("dds://" + location + ": '" + pair + "' is not KEY=VALUE");
    const std::string key = pair.substr(0, eq), value = pair.substr(eq + 1);
    try {
      if (key == "domain") options.domain_id = static_cast<std::uint32_t>(std::stoul(value));
      else if (key == "readers") options.readers = static_cast<std::uint32_t>(std::stoul(value));
      else if (key == "stream") options.stream = value;
      else if (key == "timeout") {
        const auto ms = std::chrono::milliseconds(static_cast<long>(std::stod(value) * 1000));
        options.discovery_timeout = ms;
        options.ack_timeout = ms;
      } else {
        throw cli::InputError("dds://" + location + ": unknown option '" + key + "' (domain, readers, stream, timeout)");
      }
    } catch (const std::logic_error&) {
      throw cli::InputError("dds://" + location + ": bad value for '" + key + "'");
    }
  }
  if (options.domain_id > dds::kMaxDomainId) throw cli::InputError("dds://" + location + ": domain id above 230");
  return options;
}

}  // namespace

template <class R>
std::unique_ptr<formats::RecordSource<R>> open_dds_source(const std::string& location) {
  return std::make_unique<dds::DdsRecordSource<R>>(parse_options(location));
}

template <class R>
std::unique_ptr<formats::RecordSink<R>> open_dds_sink(const std::string& location, const std::string& parameters) {
  return std::make_unique<dds::DdsRecordSink<R>>(parse_options(location), parameters);
}

#define EXPLICA_DDS_ENDPOINTS(R)                                                              \
  template std::unique_ptr<formats::RecordSource<R>> open_dds_source<R>(const std::string&); \
  template std::unique_ptr<formats::RecordSink<R>> open_dds_sink<R>(const std::string&, const std::string&);
EXPLICA_DDS_ENDPOINTS(formats::Problem)
EXPLICA_DDS_ENDPOINTS(formats::Plan)
EXPLICA_DDS_ENDPOINTS(formats::LabeledPlan)
EXPLICA_DDS_ENDPOINTS(formats::FeatureSequence)
EXPLICA_DDS_ENDPOINTS(formats::Score)
EXPLICA_DDS_ENDPOINTS(formats::CvResult)
EXPLICA_DDS_ENDPOINTS(stages::Selection)

}  // namespace explica::pipelines
