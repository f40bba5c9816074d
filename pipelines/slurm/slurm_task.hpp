#pragma once
// What one Slurm job (or array task) of a --slurm run does on its node: `explica slurm-task
// SPEC [--shard K]` (K defaults to $SLURM_ARRAY_TASK_ID).  The coordinator writes SPEC, a JSON
// file in the step's work folder OUT/.explica/slurm/STEP-RUNID/ (on the shared file system):
// the stage, its header parameters (the run id the runner stamps), the inputs' paths and, per
// shard, its parameters and its range of the sharded input's records (sharding/shard_plan.hpp).
// The task cuts its range out of the input into a node-local temporary file, runs the stage and
// leaves WORK/shard-K.rec — written by the stage's own record writer under a temporary name and
// renamed when complete, so a killed task leaves nothing that looks finished.  A shard whose file
// is already there is not run again.  The task never writes the step's output, the manifest or
// the history: the coordinator checks every shard file and writes those alone.
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace explica::slurm {

struct TaskShard {
  nlohmann::json parameters;
  std::uint64_t first = 0, count = 0;  // the sharded role's records [first, first + count)
};

struct TaskSpec {
  std::string stage;
  std::string header_parameters;
  std::map<std::string, std::string> inputs;  // role -> absolute path
  std::string sharded_role;                   // empty: inputs whole (generate, whole-input stages)
  bool use_allocation_threads = true;         // `threads` = $SLURM_CPUS_PER_TASK when set
  std::vector<TaskShard> shards;
};

nlohmann::json to_json(const TaskSpec& spec);
TaskSpec task_spec_from_json(const nlohmann::json& j);
// A spec file's text; every fault a std::runtime_error naming `source` ("spec.json: not JSON:
// line 3, column 1: ...", "spec.json: not a Slurm task spec: field 'shards': ...").
TaskSpec parse_task_spec(std::string_view text, const std::string& source);

std::filesystem::path shard_file(const std::filesystem::path& work, std::size_t shard);

// Runs shard `shard` of the spec in `spec_path`'s folder; throws on failure (the command exits 2).
void run_slurm_task(const std::filesystem::path& spec_path, std::size_t shard);

}  // namespace explica::slurm
