#pragma once
// The coordinator side of `explica run --slurm`: a StepExecutor (pipelines/runner/
// step_executor.hpp) that submits each step the runner decided to run as one Slurm job array —
// a record-wise step as one array task per shard (sharding/shard_plan.hpp), any other step as an
// array of one — and leaves at run.output exactly the bytes a local run leaves.  The runner keeps
// every decision (run ids, cache, manifest, history, reports); the output folder is on a file
// system every node sees, as on every cluster.
//
//   work folder  OUT/.explica/slurm/STEP-RUNID/: spec.json (what the tasks run, slurm_task.hpp),
//                job.sh, state.json (the jobs submitted, each with the shard of its task 0),
//                cancelled.json (the jobs a coordinator cancelled), the tasks' logs
//                log-JOB_TASK.txt and their outputs shard-K.rec.  Removed when the step's
//                output is written; --slurm-keep-logs keeps the logs first, renamed by shard, in
//                OUT/.explica/slurm-logs/STEP-RUNID/.
//   checks       the coordinator alone reads every shard file through (framing, record count and
//                content hash checked by the reader), checks that each carries the step's header,
//                and writes the step's output with the same record writer a local run uses.
//   arrays       one array per submission, cut in blocks of the cluster's MaxArraySize (`scontrol
//                show config`; indices stay below it), each with %N of --slurm-max-jobs; at most N
//                tasks of the run are queued at once across steps (the rest are submitted as
//                tasks end).
//   state        one squeue for every job of the run per --slurm-poll interval, backing off while
//                nothing changes (slurm_queue.hpp); scontrol only for a task that left the queue
//                without its shard file; never sacct.  A task has succeeded when its shard file
//                is there.
//   failures     a task that ended without its shard file is a failed attempt; while this run's
//                attempts allow (--slurm-retries, counted per run: a new run starts every shard it
//                submits at attempt 1) its shard is resubmitted, asking for that attempt's mem and
//                time (runner/slurm_resources.hpp), else the step fails naming the job, Slurm's
//                state and reason, the exit code, the log and its last lines ("out of memory" when
//                the log says the job exceeded its --mem).
//   interrupts   SIGINT/SIGTERM: every job this process submitted (or took over) is scancelled and
//                noted in cancelled.json, then the run stops (exit 130); shard files that were
//                complete stay in the work folder, the step's output is never written half.
//   restarts     the work folder is keyed by the run id: a coordinator started again (after kill
//                -9, or after Ctrl-C) takes the shard files that are there, follows the tasks of its
//                predecessor that squeue still shows pending or running — except those noted as
//                cancelled — and submits only the rest.  A followed task that ends cancelled is
//                resubmitted and not counted as a failure.
//   dependencies a step's run id hashes its inputs' contents, so the runner starts a step once its
//                inputs are written; independent steps run side by side (-j, default for --slurm:
//                8), each its own arrays.  Decision: no afterok chains between steps — a job
//                submitted before its input exists could not carry the run id the cache needs.
//   progress     per step, after each poll that changed something: tasks pending (with Slurm's
//                reasons: Priority, Resources, BeginTime, NodeDown, requeued, ...) / running / done /
//                failed, records/s (on a terminal one line that updates in place).
//   record       the step's jobs, nodes, attempts, elapsed time, --mem and measured peak memory go
//                into the manifest ("execution") and the history (`explica log`).
#include <memory>
#include <nlohmann/json.hpp>

#include "pipelines/runner/step_executor.hpp"
#include "pipelines/slurm/slurm_options.hpp"

namespace explica::slurm {

class SlurmStepExecutor final : public pipelines::StepExecutor {
 public:
  // Installs the SIGINT/SIGTERM handler while it lives.
  explicit SlurmStepExecutor(SlurmOptions options);
  ~SlurmStepExecutor() override;
  nlohmann::json execute(const pipelines::StageKind& kind, pipelines::StageRun& run, const pipelines::StepExecution& step) override;
  bool interrupted() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace explica::slurm
