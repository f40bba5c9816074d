#pragma once
// The featurize stage: labeled plans -> CRF feature sequences, one item per action a_0..a_N,
// labels encoded by the chosen scheme (stages/label_encoding.hpp).  Plans are featurized on
// `threads` workers (stages/ordered_parallel_map.hpp), each with its own grounded-task cache and
// task tables (FeaturizeCache: a problem's permuted copies are grounded, explored and enumerated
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

// The tables a featurizer builds from a task's ids (PlanFeaturizer::SharedTables) for the last
// few task shapes and public goals met: the permuted copies of a problem have the same ids, so
// they share one relaxed exploration and one exact distance table (every prefix state of every
// copy is a state the first copy's enumeration already costed).  Two are kept: a problem's
// copies arrive together, and memory stays flat.
class TaskTables {
 public:
  // The tables for `task` (a TaskCache lookup) and `public_goal`; only those `featurizer_templates` use.
  PlanFeaturizer::SharedTables get(const CachedTask& task, const std::vector<std::string>& public_goal,
                                   const FeatureTemplates& featurizer_templates);

 private:
  struct Entry {
    std::shared_ptr<const planner::Task> shape;  // keeps the task the tables refer to alive
    std::vector<planner::FactId> facts, negated;
    bool impossible = false;
    PlanFeaturizer::SharedTables tables;
  };
  std::list<Entry> entries_;  // most recent first
};

// What one worker of featurize or score keeps between plans: grounded tasks and distance tables.
struct FeaturizeCache {
  TaskCache tasks;
  TaskTables tables;
};

// A FeaturizeCache borrowed from this process's pool for one worker thread of a stage run, and
// given back when the run ends, so the next run (a distributed worker's next shard, a
// pipeline's score step after featurize) finds the tasks and tables already made.  Both caches
// are keyed by content (the problem texts, a task's shape), so what a record gets does not
// depend on what ran before.  Measured: featurize of 930 permuted rover plans (30 problems x 31
// copies) in 38 shards of 25 on one worker grounded 66 tasks without the pool (each shard
// grounds again the problem whose copies a shard boundary split), 30 with it, as the local run
// does.  The pool keeps at most as many caches as were ever used at once (one per thread), each
// bounded (TaskCache, TaskTables).
class PooledFeaturizeCache {
 public:
  PooledFeaturizeCache();
  ~PooledFeaturizeCache();
  PooledFeaturizeCache(PooledFeaturizeCache&& other) noexcept : cache_(std::move(other.cache_)) {}
  PooledFeaturizeCache& operator=(PooledFeaturizeCache&&) = delete;
  FeaturizeCache& get() { return *cache_; }

 private:
  std::unique_ptr<FeaturizeCache> cache_;
};

// featurize_plan with the task and its tables taken from (and kept in) `cache`; the
// same items as featurize_plan on a freshly grounded task.
formats::FeatureSequence featurize_plan(const formats::LabeledPlan& plan, FeaturizeCache& cache,
                                        const FeaturizeParameters& parameters);

}  // namespace explica::stages
