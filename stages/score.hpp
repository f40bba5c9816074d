#pragma once
// The score stage: plans + a trained model -> predicted labels, θ and β (and the ground truth
// θ*, β* when the plans carry labels from a labeler).  Plans are scored on `threads` workers
// (stages/ordered_parallel_map.hpp) sharing the read-only model; output in input order,
// byte-identical for every thread count.
#include <string>

#include "crf/model.hpp"
#include "planner/task.hpp"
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

// One plan given as steps on a task (`explica score`, the Python module's explica.score): the
// steps featurized as the featurize stage does (public goal G: `public_goal`, or the task's goal
// when empty), labeled by the model, θ by Eq. 6 and β by Eq. 7.  The steps must be valid on the
// task (the caller validates them first).
struct PlanScore {
  std::vector<formats::StepLabel> labels;  // entry 0 for a_0
  double theta = formats::kUndefined;
  double beta = formats::kUndefined;
};
PlanScore score_plan(const planner::Task& task, const std::vector<std::string>& steps,
                     const std::vector<std::string>& public_goal, const crf::Model& model,
                     const FeatureTemplates& templates, LabelScheme scheme, const std::string& plan_id);

}  // namespace explica::stages
