#pragma once
// The train stage: FeatureSequence records -> a CRF model (crf/).  L-BFGS and its relatives are
// batch methods, so the stage holds the corpus, in the CRF's compact form (crf/dataset.hpp: about
// 1.4 bytes per binary attribute occurrence), not as records; everything before and after it streams.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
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

// What training a corpus will cost, estimated from its counts before the first iteration (issue
// 31: an untyped domain's permuted corpus had 1,663 label pairs and trained 10 iterations in 36
// minutes).  Decision, how it estimates (deterministic: counts only, never a clock):
//  - features F = min(attributes x labels, attribute occurrences) state features (crfsuite makes
//    one per (attribute, label) pair seen) + labels^2 transitions + 2 labels (START, END);
//  - memory = F doubles x (2 x L-BFGS memories + 4) (weights, gradient, direction, the stored
//    pairs) + the forward-backward tables of the longest sequence per thread (4 x length x labels
//    + labels^2 doubles);
//  - work per gradient = 3 x items x labels^2 (forward, backward, pair marginals) + attribute
//    occurrences x min(labels, F / attributes); iterations = max_iterations, or 100 when 0 (the
//    stopping rules usually fire between 30 and 300); seconds = work x iterations / (5e8 x
//    threads), 5e8 being what the corpus ran at (3 x 20k x 1663^2 per 216 s iteration).
// The estimate is a guide within a factor of a few, enough to tell minutes from hours.
struct TrainingCost {
  std::size_t sequences = 0, items = 0, labels = 0, attributes = 0;
  std::uint64_t occurrences = 0;
  std::size_t current_labels = 0;  // distinct current parts of "current>next" labels (pair scheme)
  double features = 0, memory_mb = 0, minutes = 0;
  int iterations = 0;              // what the estimate assumed
  std::string describe() const;    // "600 sequences, 12345 items, 46 labels (pairs of 8 current labels), ..."
};
struct TrainBounds {
  double max_minutes = 0;    // 0: none
  double max_memory_mb = 0;  // 0: none
};
TrainingCost estimate_training(const crf::Dataset& data, const crf::TrainerOptions& options);

// `required_templates`, when given, is the template spec every sequence must have been made with
// (a cv selection's candidate): a mismatch is std::invalid_argument at the first sequence.  A
// corpus whose estimate passes a bound is refused before training: TrainingTooLarge, naming the
// counts, the estimate and the bound.  `on_estimate`, when given, sees the estimate first.
class TrainingTooLarge : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
TrainResult train(formats::RecordSource<formats::FeatureSequence>& sequences, const crf::TrainerOptions& options,
                  const std::string* required_templates = nullptr, const TrainBounds& bounds = {},
                  const std::function<void(const TrainingCost&)>& on_estimate = {});

// Reads back the provenance keys ("templates", "label_scheme") of a model's training list.
// Inline: the planning front of `explica` (pipelines/main.cpp) reads models without linking the
// trainers (train.cpp's object pulls in every training algorithm and SuiteSparse).
inline std::string provenance_value(const std::vector<formats::KeyValue>& training, const std::string& key,
                                    const std::string& fallback) {
  for (const auto& kv : training)
    if (kv.key == key) return kv.value;
  return fallback;
}

}  // namespace explica::stages
