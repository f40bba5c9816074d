#pragma once
// Runs a pipeline's steps over record files, as DVC's `repro` does.  For each step, in order
// (or side by side with -j, as the steps' inputs allow), one decision that `status`, `run
// --dry-run` and the run itself share (plan_step in the .cpp), so they always agree:
//   up to date  the manifest's run id is the step's run id now and its output is the bytes it
//               made (stat cache; --verify reads every byte);
//   restored    the run cache has seen this run id: its output is linked back from the
//               content-addressed cache instead of recomputed ("[model] restored from cache");
//   runs        with the reason: "never run", "parameter c2 1.0 → 0.5", "input model reruns",
//               "stage score version 2 → 3", "output changed on disk", "output missing".
// Staleness is transitive: a step whose input step reruns is listed as running ("input X
// reruns"), since its run id hashes that input's new content.  When a rerun makes the same bytes
// as before, the steps after it find their run ids unchanged and stay up to date (so a run may
// execute fewer steps than --dry-run listed, never more).  Every output made or restored goes
// into the cache (pipelines/versioning/), and each run that changed the dataset appends a version
// to the pipeline's history log.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipelines/runner/pipeline_definition.hpp"
#include "pipelines/runner/step_executor.hpp"

namespace explica::pipelines {

struct RunOptions {
  bool force = false;                  // rerun every step
  std::vector<std::string> only;       // run just these steps (the others' outputs are used as they are)
  bool dry_run = false;                // report what would run
  StepExecutor* executor = nullptr;    // who runs a stale step's stage (nullptr: this process)
  bool downstream = false;             // with `only`: also every step that depends on them
  int jobs = 1;                        // steps at once (independent ones); 0 = one per core
  bool wait = false;                   // wait for the output folder's lock instead of exiting 2
  bool take_lock = true;               // false when the caller holds the folder lock already
  std::filesystem::path cache;         // cache folder; empty: EXPLICA_CACHE, else OUT/.cache
  bool verify = false;                 // read every byte of every output instead of trusting the stat cache
};

enum class StepState { Fresh, Stale, Missing, Blocked, Changed };

struct StepStatus {
  std::string id;
  StepState state = StepState::Missing;
  std::string reason;
  std::string run_id;          // empty when it depends on an input that reruns
  bool restorable = false;     // the run cache has its run: a run restores it instead of running it
};

struct RunSummary {
  int ran = 0;
  int restored = 0;
  int up_to_date = 0;
  int version = 0;  // the history version this run appended (0: none, nothing changed)
};

// What `explica status` prints: for each step (of options.only, and downstream, when given) what
// a run would do and why.  Reads nothing but the outputs' stat (and bytes when they changed).
std::vector<StepStatus> pipeline_status(const PipelineDefinition& pipeline, const RunOptions& options = {});

// Runs the pipeline; returns the number of steps that ran (executed their stage).
int run_pipeline(const PipelineDefinition& pipeline, const RunOptions& options);
RunSummary run_pipeline_summary(const PipelineDefinition& pipeline, const RunOptions& options);

// The one computation of a step's identity and run id (the distributed runner calls these too).
// The identity is what the run id hashes and what the output's header is stamped with: stage,
// stage version, the parameters that can change the output (ParameterSpec::identity; `threads`
// cannot, so it stays out) in canonical form (identity_value), the inputs' content hashes, and
// the content hashes of files named by *_file parameters.
nlohmann::json step_identity(const StageKind& kind, const nlohmann::json& parameters,
                             const nlohmann::json& input_hashes, const nlohmann::json& file_hashes);
std::string step_run_id(const nlohmann::json& identity);

// For `pull`: walks the selected steps in order as a run would, calling fetch(step id, run id) for
// each step whose inputs' contents are known; fetch returns that run's output content hash when
// it can provide the output (from the local cache or a remote), else empty.
void walk_run_ids(const PipelineDefinition& pipeline, const RunOptions& options,
                  const std::function<std::string(const std::string& step, const std::string& run_id)>& fetch);

// Runs one stage kind on explicit endpoints (explica stage ...): no manifest, no caching.
void run_single_stage(const std::string& kind, const std::map<std::string, std::string>& inputs,
                      const std::string& output, const nlohmann::json& parameters);

}  // namespace explica::pipelines
