// dds:// endpoints of `explica stage`: dds://TOPIC[?domain=N&readers=N&stream=KEY&timeout=SECONDS].
// Without `domain`, EXPLICA_DDS_DOMAIN (or 0) is used, so every process of one distributed
// pipeline can be pointed at one domain from its environment.
#include <chrono>
#include <cmath>
#include <cstdlib>

#include "formats/records.hpp"
#include "formats/number_text.hpp"
#include "pipelines/dds/dds_record_stream.hpp"
#include "pipelines/endpoints/endpoint.hpp"
#include "stages/select.hpp"
#include "stages/select_for_labeling.hpp"

namespace explica::pipelines {
namespace {

// The values of a dds:// query, read by the one number rule (formats/number_text.hpp, the
// parameter checker's too): a whole unsigned integer in range, never wrapped ("-1") or
// truncated ("1.5"); a finite real in range, never nan or inf, no leading space or hex.  The
// message names the endpoint, the option and the value.
std::uint64_t exact_integer(const std::string& where, const std::string& key, const std::string& value,
                            std::uint64_t low, std::uint64_t high) {
  const auto v = formats::unsigned_from_text(value);
  if (!v || *v < low || *v > high)
    throw cli::InputError(where + ": option '" + key + "' = " + value + ": must be an integer in [" + std::to_string(low) +
                          ", " + std::to_string(high) + "]");
  return *v;
}

double finite_real(const std::string& where, const std::string& key, const std::string& value, double low, double high) {
  const auto v = formats::real_from_text(value);
  if (!v || !std::isfinite(*v) || *v < low || *v > high)
    throw cli::InputError(where + ": option '" + key + "' = " + value + ": must be a finite real in [" +
                          std::to_string(static_cast<long>(low)) + ", " + std::to_string(static_cast<long>(high)) + "]");
  return *v;
}

dds::DdsStreamOptions parse_options(const std::string& location) {
  dds::DdsStreamOptions options;
  const auto question = location.find('?');
  options.topic = location.substr(0, question);
  if (const char* domain = std::getenv("EXPLICA_DDS_DOMAIN"))
    options.domain_id = static_cast<std::uint32_t>(exact_integer("EXPLICA_DDS_DOMAIN", "domain", domain, 0, dds::kMaxDomainId));
  if (question == std::string::npos) return options;
  std::string query = location.substr(question + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string pair = query.substr(0, amp);
    query = amp == std::string::npos ? "" : query.substr(amp + 1);
    const auto eq = pair.find('=');
    if (eq == std::string::npos) throw cli::InputError("dds://" + location + ": '" + pair + "' is not KEY=VALUE");
    const std::string key = pair.substr(0, eq), value = pair.substr(eq + 1);
    const std::string where = "dds://" + location;
    if (key == "domain") {
      options.domain_id = static_cast<std::uint32_t>(exact_integer(where, key, value, 0, dds::kMaxDomainId));
    } else if (key == "readers") {
      options.readers = static_cast<std::uint32_t>(exact_integer(where, key, value, 1, 1000));
    } else if (key == "stream") {
      options.stream = value;
    } else if (key == "timeout") {
      const auto ms = std::chrono::milliseconds(static_cast<long>(finite_real(where, key, value, 0, 86400) * 1000));
      options.discovery_timeout = ms;
      options.ack_timeout = ms;
    } else {
      throw cli::InputError(where + ": unknown option '" + key + "' (domain, readers, stream, timeout)");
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
EXPLICA_DDS_ENDPOINTS(stages::LabelBudgetPoint)

}  // namespace explica::pipelines
