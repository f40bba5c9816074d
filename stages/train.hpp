#pragma once
// The train stage: FeatureSequence records -> a CRF model (crf/).  L-BFGS and its relatives are
// batch methods, so the stage holds the corpus, in the CRF's compact form (crf/dataset.hpp: about
// 1.4 bytes per binary attribute occurrence), not as records; everything before and after it streams.
#include <vector>

#include "crf/model.hpp"
#include "crf/trainer.hpp"
#include "formats/record_stream.hpp"
#include "formats/records.hpp"

namespace explica::stages {

struct TrainResult {
  crf::Model model;
  crf::TrainingReport report;
  // What the model file keeps besides the trainer's own report: the feature templates and label
  // scheme the sequences were made with, so that scoring featurizes plans the same way.
  std::vector<formats::KeyValue> provenance;
};

// `required_templates`, when given, is the template spec every sequence must have been made with
// (a cv selection's candidate): a mismatch is std::invalid_argument at the first sequence.
TrainResult train(formats::RecordSource<formats::FeatureSequence>& sequences, const crf::TrainerOptions& options,
                  const std::string* required_templates = nullptr);

// Reads back the provenance keys ("templates", "label_scheme") of a model's training list.
std::string provenance_value(const std::vector<formats::KeyValue>& training, const std::string& key,
                             const std::string& fallback);

}  // namespace explica::stages
