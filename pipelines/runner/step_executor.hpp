#pragma once
// How one step's stage is executed once the runner has decided that it runs.  The runner owns
// every decision (what is stale, run ids, the cache, the manifest, the reports); an executor only
// runs the stage of one step and must leave at run.output exactly the bytes that running it in
// this process leaves.  The default runs it here; pipelines/distributed/ hands it to workers,
// pipelines/slurm/ submits it as Slurm jobs.
// An executor may be called from several threads at once (independent steps run side by side).
#include <string>

#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::pipelines {

struct StepExecution {
  std::string pipeline;  // pipeline name
  std::string step_id;   // the step's id in the pipeline
  std::string run_id;    // the step's run id (what the cache and the manifest key on)
  nlohmann::json slurm;     // the step's [steps.slurm] table (resources for pipelines/slurm/), or null
  nlohmann::json previous;  // how the step's last run was executed (its manifest entry's "execution"), or null
};

class StepExecutor {
 public:
  virtual ~StepExecutor() = default;
  // Returns how the stage ran, for the manifest and the history beside the step (run --slurm:
  // job ids, nodes, attempts, elapsed time, peak memory), or null when there is nothing to say.
  virtual nlohmann::json execute(const StageKind& kind, StageRun& run, const StepExecution& step) = 0;
};

// Runs the stage in this process: kind.run(run).
class LocalStepExecutor final : public StepExecutor {
 public:
  nlohmann::json execute(const StageKind& kind, StageRun& run, const StepExecution&) override {
    kind.run(run);
    return nullptr;
  }
};

}  // namespace explica::pipelines
