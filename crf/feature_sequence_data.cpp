#include "crf/feature_sequence_data.hpp"

namespace explica::crf {

void add_feature_sequence(DatasetBuilder& builder, const formats::FeatureSequence& sequence) {
  std::vector<NamedAttribute> attributes;
  for (const auto& item : sequence.items) {
    attributes.clear();
    for (const auto& a : item.attributes) attributes.push_back({a.name, a.value});
    builder.add_item(attributes, item.label);
  }
  builder.end_sequence(sequence.sequence_id, sequence.group_id);
}

Dataset read_feature_sequences(formats::RecordSource<formats::FeatureSequence>& source) {
  DatasetBuilder builder;
  formats::FeatureSequence record;
  while (source.next(record)) add_feature_sequence(builder, record);
  return builder.finish();
}

EncodedSequence encode_feature_sequence(const Model& model, const formats::FeatureSequence& sequence) {
  EncodedSequence out;
  std::vector<NamedAttribute> attributes;
  for (const auto& item : sequence.items) {
    attributes.clear();
    for (const auto& a : item.attributes) attributes.push_back({a.name, a.value});
    model.encode_item(attributes, out);
  }
  return out;
}

}  // namespace explica::crf
