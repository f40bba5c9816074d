#pragma once
// The score stage: plans + a trained model -> predicted labels, θ and β (and the ground truth
// θ*, β* when the plans carry labels from a labeler).  Plans are scored on `threads` workers
// (stages/ordered_parallel_map.hpp) sharing the read-only model; output in input order,
// byte-identical for every thread count.
#include <string>

#include "crf/model.hpp"
#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"

namespace explica::stages {

struct ScoreParameters {
  FeatureTemplates templates;              // must be those the model was trained with
  LabelScheme scheme = LabelScheme::Pair;
  std::string explicability = "eq6";
  std::string predictability = "eq7";
  std::string model_id;                    // content hash of the model file, copied into each Score
  unsigned threads = 0;                    // 0 = one per core
};

void score(formats::RecordSource<formats::LabeledPlan>& plans, const crf::Model& model,
           formats::RecordSink<formats::Score>& out, const ScoreParameters& parameters);

// A plan's feature items in the model's ids (names the model does not know are dropped).
crf::EncodedSequence encode_items(const crf::Model& model, const std::vector<formats::FeatureItem>& items);

// Predicted labels of one plan (entry 0 for a_0), from its feature items.
std::vector<formats::StepLabel> predict_labels(const crf::Model& model, const std::vector<formats::FeatureItem>& items,
                                               LabelScheme scheme);

}  // namespace explica::stages
