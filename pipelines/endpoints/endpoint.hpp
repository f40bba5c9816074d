#pragma once
// Where a stage's stream comes from or goes to: a record file (a path) or a DDS topic
// ("dds://TOPIC").  Stages see only RecordSource / RecordSink; this is the one place that
// turns an endpoint into one.
#include <filesystem>
#include <memory>
#include <string>

#include "formats/record_file_stream.hpp"
#include "formats/record_stream.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/endpoints/output_paths.hpp"

namespace explica::pipelines {

struct Endpoint {
  enum class Kind { File, Dds };
  Kind kind = Kind::File;
  std::string location;  // file path, or topic name

  static Endpoint parse(const std::string& text);
  std::string to_string() const { return kind == Kind::Dds ? "dds://" + location : location; }
  bool is_file() const { return kind == Kind::File; }
};

// DDS endpoints are opened by functions the DDS transport provides (pipelines/dds); they are
// declared here so this header stays free of Cyclone's.
template <class R>
std::unique_ptr<formats::RecordSource<R>> open_dds_source(const std::string& topic);
template <class R>
std::unique_ptr<formats::RecordSink<R>> open_dds_sink(const std::string& topic, const std::string& parameters_json);

template <class R>
std::unique_ptr<formats::RecordSource<R>> open_source(const Endpoint& endpoint) {
  if (endpoint.kind == Endpoint::Kind::Dds) return open_dds_source<R>(endpoint.location);
  return std::make_unique<formats::RecordFileSource<R>>(endpoint.location);
}

template <class R>
std::unique_ptr<formats::RecordSink<R>> open_sink(const Endpoint& endpoint, const std::string& parameters_json) {
  if (endpoint.kind == Endpoint::Kind::Dds) return open_dds_sink<R>(endpoint.location, parameters_json);
  require_output_folder(endpoint.location, "output");  // folders are made by the runner, never here
  return std::make_unique<formats::RecordFileSink<R>>(endpoint.location, parameters_json);
}

}  // namespace explica::pipelines
