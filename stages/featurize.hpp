#pragma once
// The featurize stage: labeled plans -> CRF feature sequences, one item per action a_0..a_N,
// labels encoded by the chosen scheme (stages/label_encoding.hpp).  Plans are featurized on
// `threads` workers (stages/ordered_parallel_map.hpp), each with its own grounded-task cache;
// the output is in input order and byte-identical for every thread count.
#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"

namespace explica::stages {

struct FeaturizeParameters {
  FeatureTemplates templates;              // "paper" by default
  LabelScheme scheme = LabelScheme::Pair;
  unsigned threads = 0;                    // 0 = one per core
};

// Plans without labels (labels empty) give unlabeled sequences, for tagging.  A plan whose
// labels do not number actions + 1, or whose actions do not apply, is an error naming it.
void featurize(formats::RecordSource<formats::LabeledPlan>& plans, formats::RecordSink<formats::FeatureSequence>& out,
               const FeaturizeParameters& parameters);

formats::FeatureSequence featurize_plan(const formats::LabeledPlan& plan, const planner::Task& task,
                                        const FeaturizeParameters& parameters);

}  // namespace explica::stages
