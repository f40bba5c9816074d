#pragma once
// How a step is cut for workers — the decisions, per stage kind:
//
//   record-wise  generate, solve, label, permute, featurize, score, synthesize: each output record
//                depends on one input record only (and on whole side inputs such as the model),
//                and every seed is derived from the record itself, never from its position in a
//                batch: generate draws problem i from (seed, first_index + i), permute seeds from
//                (seed, plan_id), label/featurize/score/synthesize are pure per record, solve
//                is a deterministic search per problem.  So the step's output is the
//                concatenation, in input order, of the shards' outputs: shard k gets input
//                records [kR, (k+1)R) of the sharded role (generate: problems
//                first_index + kR ... of count min(R, rest)).  A worker may set such a shard's
//                `threads` to its own --threads (these stages' outputs do not depend on it).
//   whole-input  train, select (it groups scores by candidate set across records), and every
//                stage kind not listed here (cv, evaluate, kinds added later): one shard, every
//                input shipped whole, the step's own parameters untouched (train's result may
//                depend on its thread count).
//   coordinator  a step with a parameter naming a file (`*_file`: labels_file, manifest_file):
//                without a shared file system a worker cannot read it, so it runs in the
//                coordinator's process, as a local run would.
#include <optional>
#include <string>

#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::distributed {

enum class StepPlacement { RecordWise, WholeInput, Coordinator };

struct ShardPlan {
  StepPlacement placement = StepPlacement::WholeInput;
  std::string sharded_role;  // record-wise with an input: the role cut into shards; empty for generate
};

ShardPlan plan_step(const pipelines::StageKind& kind, const pipelines::StageRun& run);

}  // namespace explica::distributed
