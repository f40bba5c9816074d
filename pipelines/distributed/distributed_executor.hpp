#pragma once
// The coordinator side of `explica run --distributed`: a StepExecutor (pipelines/runner/
// step_executor.hpp) that hands each step the runner decided to run to `explica worker`
// processes over DDS, and leaves at run.output exactly the bytes a local run leaves.
//
//   record-wise steps are cut into shards of `shard_size` input records (shard_plan.hpp), handed
//   to the alive workers (at most kInFlightPerWorker each, so a worker always has the next
//   shard queued), and the results are written in input order with formats::RecordFileWriter;
//   whole-input steps are one shard for one worker, whose whole output file is written as it is.
//   A worker lost (lease expired) or gone (SIGINT/SIGTERM) gives its unfinished shards back
//   to the others; a shard's result is taken once (a late duplicate is dropped by shard id).
//   With no compatible worker alive for `wait` seconds while work is left, the step fails with a
//   DistributedRunError: the runner keeps every step that finished (manifest), so the next run
//   resumes from there.  `explica run` exits 2 then, as `explica dds` does on a transport failure
//   (decision: the run could not be carried out; it is not a negative answer about the data).  Progress per step on stderr every 2 s: shards done/total, workers
//   alive, records/s.
//
// The coordinator holds the step's inputs in memory while it runs (shards are resent from there).
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>

#include "pipelines/runner/step_executor.hpp"

namespace explica::distributed {

struct DistributedOptions {
  std::uint32_t domain_id = 0;
  unsigned min_workers = 1;       // workers to wait for before the first step is handed out
  // Input records per shard of a record-wise step (also Slurm's array tasks: --shard-size).
  // Measured (distributed_bench --problems 300 --overhead: shards of 1 against one shard per
  // step, load average 7 on 2 cores): a shard costs 0.64 ms of worker CPU and 0.12 ms of
  // coordinator CPU beside its records (1.6 ms and 0.2 ms before side inputs were kept and the
  // worker kept its stage thread, folder and heap); a record costs 0.57 ms (solve, FF) and
  // 4.7 ms (synthesize, max_evaluations 20000).  Per step, the share lost is o/(R c) for the
  // overhead plus about R W / (2 N) for the last shards when W workers share N records; least
  // at R = sqrt(2 N o / (W c)): 18 for synthesize and 52 for solve at N = 2,000, W = 2.
  // Decision: 25, near the best for the CPU-bound stage the scaling goal is about (1.9 % lost
  // there, against 1.8 % at 18), while solve with one worker loses 4.5 % to its shards'
  // overhead (0.64 ms on 25 x 0.57 ms), inside the +10 % goal.
  std::uint64_t shard_size = 25;
  double wait_seconds = 60;       // longest time without any worker while work is left
  std::chrono::milliseconds lease{2000};  // the coordinator's own liveliness lease
};

inline constexpr unsigned kInFlightPerWorker = 2;

// No worker (or too few) within --wait seconds.
class DistributedRunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DistributedStepExecutor final : public pipelines::StepExecutor {
 public:
  explicit DistributedStepExecutor(DistributedOptions options);
  ~DistributedStepExecutor() override;
  void execute(const pipelines::StageKind& kind, pipelines::StageRun& run, const pipelines::StepExecution& step) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace explica::distributed
