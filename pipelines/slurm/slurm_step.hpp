#pragma once
// One step of `explica run --slurm` on the cluster, from its work folder to its output: what
// SlurmStepExecutor::execute does, as named parts (slurm_executor.hpp tells the whole story).
//
//   prepare           the work folder OUT/.explica/slurm/STEP-RUNID/: spec.json, job.sh
//   take_over         shards whose file is there are done; tasks an earlier coordinator of this
//                     run submitted and squeue still lists as queued are followed (attempt 1 of
//                     this run), except those it noted as cancelled (cancelled.json)
//   submit_missing    every shard neither done nor queued, within the run's --slurm-max-jobs
//                     budget: one sbatch per attempt number (each asks for that attempt's mem
//                     and time) and per block of MaxArraySize shards (array indices must stay
//                     below it; job.sh adds the block's first shard to $SLURM_ARRAY_TASK_ID)
//   read_poll         each poll of the run's queue (slurm_queue.hpp): states, reasons, nodes;
//                     a task that left the queue (or ended) without its shard file has ended:
//                     task_ended (scontrol only for tasks squeue no longer lists)
//   task_ended        a task queued by an earlier run and cancelled (or gone) is resubmitted
//                     and never counted; else a failed attempt: resubmitted while this run's
//                     --slurm-retries allow, else the step fails with Slurm's words and the log
//   write_output      every shard read through and the step's output written (as a local run)
//   finish            logs kept (--slurm-keep-logs) or removed with the work folder; the
//                     execution record for the manifest and `explica log`
//
// Default memory: a step without mem asks for its measured need (the peak the tasks of its last
// run reported, x1.5 + 64 MB) or, never measured, an estimate (256 MB + 4 x the input bytes a
// task reads), in multiples of 64 MB — instead of no --mem, which on a cluster without
// DefMemPerCPU gives each job a whole node's memory (one task per node).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pipelines/runner/step_executor.hpp"
#include "pipelines/slurm/slurm_options.hpp"
#include "pipelines/slurm/slurm_queue.hpp"
#include "pipelines/slurm/slurm_task.hpp"

namespace explica::slurm {

class SlurmStep {
 public:
  // `check_signal` throws SlurmInterrupted once a signal arrived (after cancelling the run).
  SlurmStep(const SlurmOptions& options, RunQueue& queue, const pipelines::StageKind& kind, pipelines::StageRun& run,
            const pipelines::StepExecution& exec, std::function<void()> check_signal);
  // Runs the step to its output; returns the execution record (jobs, nodes, attempts, ...).
  nlohmann::json run();

 private:
  struct Shard {
    std::string job;        // array job of its current attempt; empty: not queued
    std::size_t index = 0;  // its task in that array (shard - the array's offset)
    unsigned attempts = 0;  // submissions by this run (a task taken over counts as one)
    bool adopted = false;   // the current attempt was submitted by an earlier run
    bool done = false;
    std::string state, reason, mem, time;  // squeue's; what the current attempt asked for
    unsigned restarts = 0;
    std::uint64_t records = 0;  // input records (generate: problems), for records/s
  };
  struct Job {
    std::string id;
    std::size_t offset = 0;  // shard of array task 0
  };

  void prepare();
  void take_over();
  void submit_missing();
  void submit(const std::vector<std::size_t>& shards, unsigned attempt, std::size_t offset);
  void read_poll(const QueuePoll& poll);
  void task_ended(std::size_t k, const TaskState* listed);
  void print_progress(bool final);
  void write_output();
  nlohmann::json finish();
  void save_state();
  void fail(const std::string& what);
  std::optional<std::uint64_t> default_mem_mb() const;
  std::string task_id(std::size_t k) const { return shards_[k].job + "_" + std::to_string(shards_[k].index); }
  std::filesystem::path log_of(std::size_t k) const;

  const SlurmOptions& options_;
  RunQueue& queue_;
  const pipelines::StageKind& kind_;
  pipelines::StageRun& run_;
  const pipelines::StepExecution& exec_;
  std::function<void()> check_signal_;

  pipelines::SlurmResources res_;
  std::optional<std::uint64_t> default_mem_;
  bool cut_ = false;
  TaskSpec spec_;
  std::filesystem::path output_, work_;
  std::vector<Shard> shards_;
  std::vector<Job> jobs_;          // every job of this run id (earlier coordinators' too): state.json
  std::vector<std::string> mine_;  // the jobs this coordinator submitted or follows
  std::size_t queued_ = 0;         // slots of the run's budget this step holds
  unsigned failed_attempts_ = 0;
  std::set<std::string> nodes_;
  std::uint64_t peak_kb_ = 0;
  std::chrono::steady_clock::time_point started_;
  std::string last_progress_;
};

}  // namespace explica::slurm
