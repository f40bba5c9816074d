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
  // coordinator CPU beside its records; a record costs 0.57 ms (solve, FF) and 4.7 ms
  // (synthesize, max_evaluations 20000).  Per step, the share lost is o/(R c) for the overhead
  // plus about R W / (2 N) for the last shards when W workers share N records.  The decision
  // was 25 from these, with solve on one worker expected to lose 4.5 %; it lost 12-16 %
  // (distributed_bench --problems 2000, idle machine, issue 26).  With the waits between shards
  // gone (worker_loop.cpp: the stage thread takes the next shard itself, inputs written and
  // results published on another thread; the coordinator hands a shard out as it is cut) the
  // worker's stage thread is busy 97.5 % of the step, so what is left is the stage's own cost
  // per call on the stage thread (opening, compressing, fsyncing and renaming its files, its
  // thread): `distributed_bench --problems 300 --overhead`, "per shard on the worker's stage
  // thread": solve 0.58 ms and synthesize 0.98 ms at load average 0.2 (1.0 and 1.4-2.8 ms at
  // load 3); 0.77 ms of worker CPU per shard.  Decision (measured, loopback, 2,000 problems, three
  // rounds of 25 and 50 alternated, each started with the machine >= 90 % idle, load average
  // 1.7-2.6 from other work): 50.  Solve on one worker +5.9 % and +4.0 % against +15.3 %,
  // +13.6 % and +11.8 % at 25 (a third round at 50, disturbed: +24.2 %); synthesize on two
  // workers 1.90x against 1.88x in the one undisturbed round (the tail, R W / (2 N) = 2.5 %,
  // costs about what the halved overhead gives back there).
  std::uint64_t shard_size = 50;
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
  nlohmann::json execute(const pipelines::StageKind& kind, pipelines::StageRun& run, const pipelines::StepExecution& step) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace explica::distributed
