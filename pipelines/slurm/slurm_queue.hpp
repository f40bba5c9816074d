#pragma once
// What the Slurm queue holds of one `explica run --slurm`, seen from the coordinator: the jobs
// of every step (steps run side by side, each on its own thread of the runner), polled with ONE
// squeue for all of them per interval, and the run's budget of queued tasks.
//
//   polling   one thread asks `squeue` for every job of the run, every `interval` (--slurm-poll,
//             default 10 s; snakemake-executor-plugin-slurm polls every 40 s); while nothing
//             changes (the same state and reason for every task) the interval doubles, up to 6
//             times the base, and comes back to the base as soon as something changes or a job
//             is submitted.  The steps wait for the next poll (wait_for_poll) and read their
//             tasks in it; a poll names the jobs it asked about, so a job submitted after it
//             started is never taken as gone.  squeue failing (slurmctld busy or restarting) is
//             asked again at the next interval; after a minute of failures the steps fail.
//   budget    --slurm-max-jobs N: at most N tasks of this run in the queue (pending or running)
//             across steps; a step takes slots for what it submits (take_slots) and gives one
//             back for each task that ended.  0: no limit but the cluster's own.
//   cancel    cancel_all (Ctrl-C, SIGTERM, a failed step's siblings at the end) scancels every
//             job watched and notes each in its step's work folder (cancelled.json), so that the
//             next run resubmits those shards instead of following tasks this run cancelled.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "pipelines/slurm/slurm_client.hpp"

namespace explica::slurm {

struct QueuePoll {
  std::uint64_t generation = 0;             // 0: no poll yet
  std::set<std::string> jobs;               // the jobs this poll asked about
  std::map<std::string, TaskState> tasks;   // "JOB_TASK" -> state, of those jobs
  std::string error;                        // squeue's last failure, when it has failed since the last success
  std::chrono::steady_clock::duration failing_for{};
};

class RunQueue {
 public:
  // `interrupted` is asked while waiting (a signal arrived): waits return at once.
  RunQueue(std::chrono::milliseconds interval, unsigned max_jobs, std::function<bool()> interrupted);
  ~RunQueue();
  RunQueue(const RunQueue&) = delete;
  RunQueue& operator=(const RunQueue&) = delete;

  // A job submitted (or taken over from an earlier run) by the step whose work folder is `work`.
  void watch(const std::string& job, const std::filesystem::path& work);
  void forget(const std::vector<std::string>& jobs);
  // Blocks until a poll newer than `seen` has finished (or an interrupt); updates `seen`.
  QueuePoll wait_for_poll(std::uint64_t& seen);

  // Up to `wanted` slots of the --slurm-max-jobs budget (all of them without a limit).
  std::size_t take_slots(std::size_t wanted);
  void force_slots(std::size_t n);  // tasks already queued (taken over): counted, never refused
  void give_back_slots(std::size_t n);
  unsigned max_jobs() const { return max_jobs_; }

  // MaxArraySize of the cluster, asked once.
  std::size_t max_array_size();

  // scancels every job watched (or those of `only` still watched), notes them in their work
  // folders and stops watching them; returns their ids.
  std::vector<std::string> cancel_all();
  std::vector<std::string> cancel(const std::vector<std::string>& only);

 private:
  void poll_loop();
  std::vector<std::string> cancel_watched(const std::vector<std::string>* only);

  const std::chrono::milliseconds base_;
  const unsigned max_jobs_;
  std::function<bool()> interrupted_;
  std::mutex mutex_;
  std::condition_variable changed_;           // a poll finished, or stop
  std::condition_variable wake_poller_;       // a job was submitted, or stop
  std::map<std::string, std::filesystem::path> watched_;  // job -> its step's work folder
  QueuePoll last_;
  std::size_t queued_ = 0;
  std::mutex config_mutex_;
  std::optional<std::size_t> max_array_size_;
  bool nudged_ = false, stop_ = false;
  std::thread poller_;
};

// The jobs noted as cancelled in a work folder (cancelled.json), and noting more.
std::set<std::string> cancelled_jobs(const std::filesystem::path& work);
void note_cancelled(const std::filesystem::path& work, const std::vector<std::string>& jobs);

}  // namespace explica::slurm
