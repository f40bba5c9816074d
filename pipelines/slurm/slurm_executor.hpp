#pragma once
// The coordinator side of `explica run --slurm`: a StepExecutor (pipelines/runner/
// step_executor.hpp) that submits each step the runner decided to run as one Slurm job array —
// a record-wise step as one array task per shard (sharding/shard_plan.hpp), any other step as an
// array of one — and leaves at run.output exactly the bytes a local run leaves.  The runner keeps
// every decision (run ids, cache, manifest, history, reports); the output folder is on a file
// system every node sees, as on every cluster.
//
//   work folder  OUT/.explica/slurm/STEP-RUNID/: spec.json (what the tasks run, slurm_task.hpp),
//                job.sh, state.json (the job ids submitted, attempts per shard), the tasks' logs
//                log-SHARD.JOBID.txt and their outputs shard-K.rec.  Removed when the step's
//                output is written.
//   checks       the coordinator alone reads every shard file through (framing, record count and
//                content hash checked by the reader), checks that each carries the step's header,
//                and writes the step's output with the same record writer a local run uses.
//   state        squeue (finished tasks stay listed for MinJobAge) and scontrol, never sacct; a
//                task has succeeded when its shard file is there.
//   failures     a task that ended without its shard file is a failed attempt; with attempts left
//                (--slurm-retries) its shard is resubmitted, else the step fails naming the job,
//                Slurm's state and reason, the exit code, the log and its last lines ("out of
//                memory" when the log says the job exceeded --slurm-mem).
//   interrupts   SIGINT/SIGTERM: every job this process submitted (or took over) is scancelled,
//                then the run stops (exit 130); shard files that were complete stay in the work
//                folder, the step's output is never written half.
//   restarts     the work folder is keyed by the run id: a coordinator started again (after kill
//                -9) takes the shard files that are there, follows the tasks of its predecessor
//                that squeue still shows pending or running, and submits only the rest.
//   dependencies a step's run id hashes its inputs' contents, so the runner starts a step once its
//                inputs are written; independent steps run side by side (-j, default for --slurm:
//                8), each its own array.  Decision: no afterok chains between steps — a job
//                submitted before its input exists could not carry the run id the cache needs.
//   progress     per step, every 2 s: jobs pending / running / done / failed, records/s (on a
//                terminal one line that updates in place).
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "pipelines/runner/step_executor.hpp"

namespace explica::slurm {

struct SlurmResources {
  std::string partition, account, time, mem;  // empty: the cluster's default
  unsigned cpus = 0;                          // --cpus-per-task; 0: the cluster's default
};

struct SlurmOptions {
  SlurmResources resources;                   // for every step; [steps.slurm] overrides per step
  unsigned retries = 0;                       // resubmissions of a failed task
  std::uint64_t shard_size = 50;              // input records per array task of a record-wise step
  std::chrono::milliseconds poll{300};        // squeue at most this often per step
  std::string explica;                        // the binary the jobs run; empty: this process's
};

// A step failed on the cluster (the message says which job, why, and where its log is).
class SlurmRunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// SIGINT or SIGTERM arrived: the jobs were cancelled.
class SlurmInterrupted : public SlurmRunError {
 public:
  using SlurmRunError::SlurmRunError;
};

// The resources of one step: the run's, overridden by the step's [steps.slurm] table (keys
// partition, account, time, mem, cpus; checked by the pipeline loader).
SlurmResources step_resources(const SlurmResources& run, const nlohmann::json& step_table);

class SlurmStepExecutor final : public pipelines::StepExecutor {
 public:
  // Installs the SIGINT/SIGTERM handler while it lives.
  explicit SlurmStepExecutor(SlurmOptions options);
  ~SlurmStepExecutor() override;
  void execute(const pipelines::StageKind& kind, pipelines::StageRun& run, const pipelines::StepExecution& step) override;
  bool interrupted() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace explica::slurm
