#pragma once
// The project's FeatureSequence records (formats/records.hpp) as CRF data: each record is one
// sequence, its group_id the cross-validation group, each item's `label` its label.
#include "crf/dataset.hpp"
#include "crf/model.hpp"
#include "formats/records.hpp"
#include "formats/record_stream.hpp"

namespace explica::crf {

void add_feature_sequence(DatasetBuilder& builder, const formats::FeatureSequence& sequence);
// Reads the whole stream into a data set.  With threads >= 2, one thread decodes the records while
// the caller interns their names (a two-stage pipeline over batches of records; the data set is
// the same, built in the same order): reading was a serial second of a 15,000-sample training,
// which alone kept two threads from 1.8x (issue 26).  An exception of the source (a corrupt
// record) reaches the caller as it would with one thread, after the records before it.
Dataset read_feature_sequences(formats::RecordSource<formats::FeatureSequence>& source, unsigned threads = 1);
// A record's items in a model's ids (unknown attributes dropped).
EncodedSequence encode_feature_sequence(const Model& model, const formats::FeatureSequence& sequence);

}  // namespace explica::crf
