#include "pipelines/endpoints/endpoint.hpp"

namespace explica::pipelines {

Endpoint Endpoint::parse(const std::string& text) {
  constexpr std::string_view kDds = "dds://";
  if (text.rfind(kDds, 0) == 0) {
    Endpoint e{Kind::Dds, text.substr(kDds.size())};
    if (e.location.empty()) throw cli::InputError("empty DDS topic in '" + text + "'");
    return e;
  }
  if (text.empty()) throw cli::InputError("empty endpoint");
  return Endpoint{Kind::File, text};
}

}  // namespace explica::pipelines
