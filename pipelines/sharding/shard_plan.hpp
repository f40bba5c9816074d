#pragma once
// How a step is cut into shards, for `explica worker`s over DDS (pipelines/distributed/) and for
// Slurm array tasks (pipelines/slurm/) alike.  Each stage kind declares it on its StageKind
// (StageKind::sharding, catalog/stage_catalog.hpp; the catalog refuses a kind that does not):
//
//   input_records(ROLE)  generate (generated_count), solve, candidates, label, permute, featurize,
//                score, synthesize: each output record depends on one input record only (and on
//                whole side inputs such as the model), and every seed is derived from the record
//                itself, never from its position in a batch: generate draws problem i from
//                (seed, first_index + i), permute seeds from (seed, plan_id), label/featurize/
//                score/synthesize are pure per record, solve is a deterministic search per
//                problem.  So the step's output is the concatenation, in input order, of the
//                shards' outputs: shard k gets input records [kR, (k+1)R) of ROLE (generate:
//                problems first_index + kR ... of count min(R, rest)).  A worker may set such a
//                shard's `threads` to its own --threads (these stages' outputs do not depend on it).
//   whole        train, select (it groups scores by candidate set across records), cv, import_*:
//                one shard, every input shipped whole, the step's own parameters untouched
//                (train's result may depend on its thread count).
//   coordinator  a step given a parameter naming the user's files (ParameterSpec::names_file:
//                labels_file, manifest_file, tasks_file, domain_file; or file_glob): without a
//                shared file system a DDS worker cannot read them, so it runs in the
//                coordinator's process, as a local run would.  (Slurm assumes a shared file
//                system: there it is one whole-input job.)
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::sharding {

enum class StepPlacement { RecordWise, WholeInput, Coordinator };

struct ShardPlan {
  StepPlacement placement = StepPlacement::WholeInput;
  std::string sharded_role;  // record-wise with an input: the role cut into shards; empty for generate
};

ShardPlan plan_step(const pipelines::StageKind& kind, const pipelines::StageRun& run);

// One shard: its stage parameters (generate: its count and first_index) and, for a step cut by
// an input role, the range [first, first + count) of that input's records.
struct ShardRange {
  nlohmann::json parameters;
  std::uint64_t first = 0, count = 0;
};

// The shards of a step as the plan cuts it, `shard_size` records each (the last one the rest; at
// least one shard, also for an empty input).  Reads only the sharded input's end marker.
std::vector<ShardRange> cut_step(const pipelines::StageKind& kind, const pipelines::StageRun& run, const ShardPlan& plan,
                                 std::uint64_t shard_size);

}  // namespace explica::sharding
