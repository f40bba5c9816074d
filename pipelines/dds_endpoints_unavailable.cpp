// Until the DDS transport is linked in, dds:// endpoints fail with a clear message.
#include "formats/records.hpp"
#include "pipelines/endpoint.hpp"

namespace explica::pipelines {

template <class R>
std::unique_ptr<formats::RecordSource<R>> open_dds_source(const std::string& topic) {
  throw cli::InputError("dds://" + topic + ": this build has no DDS transport");
}
template <class R>
std::unique_ptr<formats::RecordSink<R>> open_dds_sink(const std::string& topic, const std::string&) {
  throw cli::InputError("dds://" + topic + ": this build has no DDS transport");
}

#define EXPLICA_DDS_ENDPOINTS(R)                                                              \
  template std::unique_ptr<formats::RecordSource<R>> open_dds_source<R>(const std::string&); \
  template std::unique_ptr<formats::RecordSink<R>> open_dds_sink<R>(const std::string&, const std::string&);
EXPLICA_DDS_ENDPOINTS(formats::Problem)
EXPLICA_DDS_ENDPOINTS(formats::Plan)
EXPLICA_DDS_ENDPOINTS(formats::LabeledPlan)
EXPLICA_DDS_ENDPOINTS(formats::FeatureSequence)
EXPLICA_DDS_ENDPOINTS(formats::Score)

}  // namespace explica::pipelines
