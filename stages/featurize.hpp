#pragma once
// The featurize stage: labeled plans -> CRF feature sequences, one item per action a_0..a_N,
// labels encoded by the chosen scheme (stages/label_encoding.hpp).  Plans are featurized on
// `threads` workers (stages/ordered_parallel_map.hpp), each with its own grounded-task cache and
// exact-distance tables (FeaturizeCache: a problem's permuted copies are grounded and enumerated
// once); the output is in input order and byte-identical for every thread count.
#include <list>
#include <memory>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"
#include "stages/task_cache.hpp"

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

// The exact goal-distance tables of the last few (task shape, public goal) pairs met: the
// templates optimal_progress and targets need the distance of every prefix state, and the
// permuted copies of a problem ask for the same states (same ids), so they share one table
// (PlanFeaturizer's second constructor).  Two are kept: a problem's copies arrive together.
class DistanceTables {
 public:
  // The table for `task` (the task a TaskCache handed out for a plan) and `public_goal`.
  std::shared_ptr<planner::ExactGoalDistance> get(const CachedTask& task, const std::vector<std::string>& public_goal);

 private:
  struct Entry {
    std::shared_ptr<const planner::Task> shape;  // keeps the task the table refers to alive
    std::vector<planner::FactId> facts, negated;
    bool impossible = false;
    std::shared_ptr<planner::ExactGoalDistance> table;
  };
  std::list<Entry> entries_;  // most recent first
};

// What one worker of featurize or score keeps between plans: grounded tasks and distance tables.
struct FeaturizeCache {
  TaskCache tasks;
  DistanceTables distances;
};

// featurize_plan with the task and the exact distances taken from (and kept in) `cache`; the
// same items as featurize_plan on a freshly grounded task.
formats::FeatureSequence featurize_plan(const formats::LabeledPlan& plan, FeaturizeCache& cache,
                                        const FeaturizeParameters& parameters);

}  // namespace explica::stages
