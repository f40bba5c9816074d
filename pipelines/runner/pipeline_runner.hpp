#pragma once
// Runs a pipeline's steps in order over record files, skipping every step whose run id (stage,
// stage version, parameters, input content hashes) matches the manifest and whose output is
// still there with the recorded content hash.  So a changed parameter reruns that step and
// everything downstream whose input actually changed, and nothing else.
#include <string>
#include <vector>

#include "pipelines/runner/pipeline_definition.hpp"
#include "pipelines/runner/step_executor.hpp"

namespace explica::pipelines {

struct RunOptions {
  bool force = false;                  // rerun every step
  std::vector<std::string> only;       // run just these steps (and their stale inputs)
  bool dry_run = false;                // report what would run
  StepExecutor* executor = nullptr;    // who runs a stale step's stage (nullptr: this process)
};

enum class StepState { Fresh, Stale, Missing, Blocked };

struct StepStatus {
  std::string id;
  StepState state = StepState::Missing;
  std::string reason;
  std::string run_id;
};

// What `explica status` prints: which steps are up to date and why the others are not.
std::vector<StepStatus> pipeline_status(const PipelineDefinition& pipeline);

// Returns the number of steps that ran.
int run_pipeline(const PipelineDefinition& pipeline, const RunOptions& options);

// Runs one stage kind on explicit endpoints (explica stage ...): no manifest, no caching.
void run_single_stage(const std::string& kind, const std::map<std::string, std::string>& inputs,
                      const std::string& output, const nlohmann::json& parameters);

}  // namespace explica::pipelines
