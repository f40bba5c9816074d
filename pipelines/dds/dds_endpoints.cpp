// The runner's dds://TOPIC endpoints (pipelines/endpoint.hpp) over this transport.  Domain,
// readers and timeout come from the environment (options_from_environment), since every
// process of one pipeline shares them.  Compiled only once the runner's endpoint header exists;
// it replaces pipelines/dds_endpoints_unavailable.cpp, which must then leave the build.
#if __has_include("pipelines/endpoint.hpp")
#include "pipelines/endpoint.hpp"

#include "formats/records.hpp"
#include "pipelines/dds/dds_record_stream.hpp"

namespace explica::pipelines {

template <class R>
std::unique_ptr<formats::RecordSource<R>> open_dds_source(const std::string& topic) {
  return std::make_unique<dds::DdsRecordSource<R>>(dds::options_from_environment(topic));
}

template <class R>
std::unique_ptr<formats::RecordSink<R>> open_dds_sink(const std::string& topic, const std::string& parameters_json) {
  return std::make_unique<dds::DdsRecordSink<R>>(dds::options_from_environment(topic), parameters_json);
}

#define EXPLICA_DDS_ENDPOINTS(R)                                                              \
  template std::unique_ptr<formats::RecordSource<R>> open_dds_source<R>(const std::string&); \
  template std::unique_ptr<formats::RecordSink<R>> open_dds_sink<R>(const std::string&, const std::string&);
EXPLICA_DDS_ENDPOINTS(formats::Problem)
EXPLICA_DDS_ENDPOINTS(formats::Plan)
EXPLICA_DDS_ENDPOINTS(formats::LabeledPlan)
EXPLICA_DDS_ENDPOINTS(formats::FeatureSequence)
EXPLICA_DDS_ENDPOINTS(formats::Score)
#undef EXPLICA_DDS_ENDPOINTS

}  // namespace explica::pipelines
#endif
