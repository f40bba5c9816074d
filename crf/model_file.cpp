#include "crf/model_file.hpp"

#include <cmath>

#include "formats/json_view.hpp"
#include "formats/record_file_stream.hpp"

namespace explica::crf {

CrfModel to_record(const Model& model, std::vector<formats::KeyValue> training) {
  CrfModel r;
  r.labels = model.labels().names();
  r.attribute_names = model.attributes().packed_names();
  r.attribute_name_ends = model.attributes().name_ends();
  r.attribute_feature_begin = model.index().attribute_begin;
  r.feature_label = model.index().feature_label;
  r.weights = model.weights();
  r.training = std::move(training);
  return r;
}

Model from_record(CrfModel r) {
  auto fail = [](const std::string& what) { throw ModelFileError("CRF model: " + what); };
  const std::size_t A = r.attribute_name_ends.size(), L = r.labels.size(), S = r.feature_label.size();
  if (r.attribute_feature_begin.size() != A + 1) fail("attribute_feature_begin must have one entry per attribute + 1");
  if (r.attribute_feature_begin.front() != 0 || r.attribute_feature_begin.back() != S)
    fail("attribute_feature_begin does not span the state features");
  for (std::size_t a = 0; a < A; ++a) {
    const auto first = r.attribute_feature_begin[a], last = r.attribute_feature_begin[a + 1];
    if (first > last) fail("attribute_feature_begin is not ascending");
    for (auto p = first; p < last; ++p) {
      if (r.feature_label[p] >= L) fail("a state feature names a label that does not exist");
      if (p > first && r.feature_label[p] <= r.feature_label[p - 1]) fail("state feature labels are not ascending");
    }
  }
  if (r.weights.size() != S + L * L + 2 * L) fail("weight count does not match the features");
  for (const double w : r.weights)
    if (!std::isfinite(w)) fail("a weight is not finite");
  FeatureIndex index;
  index.label_count = static_cast<std::uint32_t>(L);
  index.attribute_begin = std::move(r.attribute_feature_begin);
  index.feature_label = std::move(r.feature_label);
  try {
    return Model(Dictionary::from_packed(std::move(r.attribute_names), std::move(r.attribute_name_ends)),
                 Dictionary::from_names(r.labels),
                 std::move(index), std::move(r.weights));
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  return {};
}

void save_model(const std::filesystem::path& path, const Model& model, std::vector<formats::KeyValue> training) {
  formats::Json parameters = formats::Json::object();
  for (const auto& kv : training) parameters[kv.key] = kv.value;
  formats::RecordFileSink<CrfModel> sink(path, parameters.dump());
  sink.put(to_record(model, std::move(training)));
  sink.close();
}

namespace {

CrfModel upgrade(CrfModelVersion1 old) {
  CrfModel r;
  r.labels = std::move(old.labels);
  for (const auto& name : old.attributes) {
    r.attribute_names += name;
    r.attribute_name_ends.push_back(static_cast<std::uint32_t>(r.attribute_names.size()));
  }
  r.attribute_feature_begin = std::move(old.attribute_feature_begin);
  r.feature_label = std::move(old.feature_label);
  r.weights = std::move(old.weights);
  r.training = std::move(old.training);
  return r;
}

template <class R>
R read_single_record(const std::filesystem::path& path) {
  formats::RecordFileSource<R> source(path);
  R record;
  if (!source.next(record)) throw ModelFileError(path.string() + ": holds no CrfModel record");
  R extra;
  if (source.next(extra)) throw ModelFileError(path.string() + ": holds more than one CrfModel record");
  return record;
}

std::uint32_t schema_version_of(const std::filesystem::path& path) {
  const formats::RecordFileReader reader(path);
  return reader.header().record_type == CrfModel::type_name ? reader.header().schema_version : 0;
}

}  // namespace

Model load_model(const std::filesystem::path& path, std::vector<formats::KeyValue>* training) {
  CrfModel record = schema_version_of(path) == CrfModelVersion1::schema_version
                        ? upgrade(read_single_record<CrfModelVersion1>(path))
                        : read_single_record<CrfModel>(path);
  if (training) *training = record.training;
  try {
    return from_record(std::move(record));
  } catch (const ModelFileError& e) {
    throw ModelFileError(path.string() + ": " + e.what());
  }
}

}  // namespace explica::crf
