#pragma once
// The project's FeatureSequence records (formats/records.hpp) as CRF data: each record is one
// sequence, its group_id the cross-validation group, each item's `label` its label.
#include "crf/dataset.hpp"
#include "crf/model.hpp"
#include "formats/records.hpp"
#include "formats/record_stream.hpp"

namespace explica::crf {

void add_feature_sequence(DatasetBuilder& builder, const formats::FeatureSequence& sequence);
// Reads the whole stream into a data set.
Dataset read_feature_sequences(formats::RecordSource<formats::FeatureSequence>& source);
// A record's items in a model's ids (unknown attributes dropped).
EncodedSequence encode_feature_sequence(const Model& model, const formats::FeatureSequence& sequence);

}  // namespace explica::crf
