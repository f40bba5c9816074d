#pragma once
// What `explica run --slurm` was told (the --slurm-* flags, pipelines/commands/run_commands.cpp),
// and the errors a Slurm step throws — shared by the executor (slurm_executor.hpp) and each
// step's jobs (slurm_step.hpp).
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "pipelines/runner/slurm_resources.hpp"

namespace explica::slurm {

// Decisions (where the issue left the numbers open): squeue every 10 s by default (one call for
// the whole run, backing off to 60 s while nothing changes; Snakemake's plugin polls every 40 s);
// at most 1,000 tasks of a run queued at once by default (below Slurm's default MaxJobCount of
// 10,000 and the MaxSubmitJobs many sites set), so a 100,000-shard step trickles in instead of
// being refused by sbatch.
inline constexpr std::chrono::milliseconds kDefaultPoll{10'000};
inline constexpr unsigned kDefaultMaxJobs = 1000;

struct SlurmOptions {
  pipelines::SlurmResources resources;   // the run's (--slurm-KEY); [steps.slurm] overrides per step
  unsigned retries = 0;                  // resubmissions of a failed task, per run
  std::uint64_t shard_size = 50;         // input records per array task of a record-wise step
  std::chrono::milliseconds poll = kDefaultPoll;  // squeue at most this often for the whole run
  unsigned max_jobs = kDefaultMaxJobs;   // tasks of the run queued at once (and each array's %N); 0: no limit
  bool keep_logs = false;                // keep the tasks' logs in OUT/.explica/slurm-logs/ after success
  std::string explica;                   // the binary the jobs run; empty: this process's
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

}  // namespace explica::slurm
