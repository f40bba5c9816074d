// One squeue per interval for a whole run, the queued-task budget, cancelling (slurm_queue.hpp).
#include "pipelines/slurm/slurm_queue.hpp"

#include <nlohmann/json.hpp>

#include "formats/output_files.hpp"
#include "pipelines/sharding/shard_files.hpp"

namespace explica::slurm {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The most the interval grows to while nothing changes, in multiples of the base.
constexpr int kMaxBackoff = 6;

// What makes two polls "the same" for the back-off: every task's state and reason.
bool same_tasks(const std::map<std::string, TaskState>& a, const std::map<std::string, TaskState>& b) {
  if (a.size() != b.size()) return false;
  for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j)
    if (i->first != j->first || i->second.state != j->second.state || i->second.reason != j->second.reason) return false;
  return true;
}

}  // namespace

RunQueue::RunQueue(std::chrono::milliseconds interval, unsigned max_jobs, std::function<bool()> interrupted)
    : base_(std::max(interval, std::chrono::milliseconds(10))),
      max_jobs_(max_jobs),
      interrupted_(std::move(interrupted)),
      poller_([this] { poll_loop(); }) {}

RunQueue::~RunQueue() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_poller_.notify_all();
  changed_.notify_all();
  poller_.join();
}

void RunQueue::watch(const std::string& job, const fs::path& work) {
  {
    std::lock_guard lock(mutex_);
    watched_[job] = work;
    nudged_ = true;
  }
  wake_poller_.notify_all();
}

void RunQueue::forget(const std::vector<std::string>& jobs) {
  std::lock_guard lock(mutex_);
  for (const auto& j : jobs) watched_.erase(j);
}

QueuePoll RunQueue::wait_for_poll(std::uint64_t& seen) {
  std::unique_lock lock(mutex_);
  // In slices, so that a signal (which cannot notify a condition variable) is seen at once.
  while (!changed_.wait_for(lock, std::chrono::milliseconds(100), [&] { return stop_ || last_.generation > seen; }))
    if (interrupted_()) break;
  seen = std::max(seen, last_.generation);
  return last_;
}

void RunQueue::poll_loop() {
  std::chrono::milliseconds interval = base_;
  bool failing = false;
  Clock::time_point failing_since{};
  std::unique_lock lock(mutex_);
  while (!stop_) {
    auto deadline = Clock::now() + interval;
    while (!stop_ && Clock::now() < deadline) {
      wake_poller_.wait_until(lock, deadline);
      if (nudged_) {  // a job was submitted: its first state at the base interval
        nudged_ = false;
        interval = base_;
        deadline = std::min(deadline, Clock::now() + base_);
      }
    }
    if (stop_) break;
    std::vector<std::string> jobs;
    for (const auto& [job, work] : watched_) jobs.push_back(job);
    lock.unlock();
    std::map<std::string, TaskState> tasks;
    std::string error;
    try {
      tasks = query_tasks(jobs);
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    lock.lock();
    QueuePoll poll;
    poll.generation = last_.generation + 1;
    if (error.empty()) {
      failing = false;
      poll.jobs.insert(jobs.begin(), jobs.end());
      interval = same_tasks(tasks, last_.tasks) ? std::min(interval * 2, base_ * kMaxBackoff) : base_;
      poll.tasks = std::move(tasks);
    } else {
      if (!failing) failing_since = Clock::now();
      failing = true;
      poll.error = error;
      poll.failing_for = Clock::now() - failing_since;
      poll.tasks = last_.tasks;  // jobs stays empty: nobody reads a task of a failed poll
      interval = base_;
    }
    last_ = std::move(poll);
    changed_.notify_all();
  }
}

std::size_t RunQueue::take_slots(std::size_t wanted) {
  std::lock_guard lock(mutex_);
  const std::size_t granted = max_jobs_ == 0 ? wanted : std::min(wanted, queued_ < max_jobs_ ? max_jobs_ - queued_ : 0);
  queued_ += granted;
  return granted;
}

void RunQueue::force_slots(std::size_t n) {
  std::lock_guard lock(mutex_);
  queued_ += n;
}

void RunQueue::give_back_slots(std::size_t n) {
  std::lock_guard lock(mutex_);
  queued_ -= std::min(n, queued_);
}

std::size_t RunQueue::max_array_size() {
  std::lock_guard lock(config_mutex_);  // one scontrol for the run, also when steps ask at once
  if (!max_array_size_) max_array_size_ = slurm::max_array_size();
  return *max_array_size_;
}

std::vector<std::string> RunQueue::cancel_all() { return cancel_watched(nullptr); }

std::vector<std::string> RunQueue::cancel(const std::vector<std::string>& only) { return cancel_watched(&only); }

std::vector<std::string> RunQueue::cancel_watched(const std::vector<std::string>* only) {
  std::map<std::string, fs::path> jobs;
  {
    std::lock_guard lock(mutex_);
    if (!only) {
      jobs.swap(watched_);
    } else {
      for (const auto& j : *only)
        if (const auto it = watched_.find(j); it != watched_.end()) {
          jobs.insert(*it);
          watched_.erase(it);
        }
    }
  }
  std::vector<std::string> ids;
  std::map<fs::path, std::vector<std::string>> by_folder;
  for (const auto& [job, work] : jobs) {
    ids.push_back(job);
    by_folder[work].push_back(job);
  }
  if (ids.empty()) return ids;
  cancel_jobs(ids);
  for (const auto& [work, list] : by_folder) {
    try {
      note_cancelled(work, list);
    } catch (const std::exception&) {
      // The note only spares the next run a wait: a folder that cannot take it is no failure.
    }
  }
  return ids;
}

std::set<std::string> cancelled_jobs(const fs::path& work) {
  std::error_code ec;
  if (!fs::exists(work / "cancelled.json", ec)) return {};
  try {
    return nlohmann::json::parse(sharding::read_file_bytes(work / "cancelled.json")).get<std::set<std::string>>();
  } catch (const std::exception&) {
    return {};
  }
}

void note_cancelled(const fs::path& work, const std::vector<std::string>& jobs) {
  std::set<std::string> all = cancelled_jobs(work);
  all.insert(jobs.begin(), jobs.end());
  formats::replace_file(work / "cancelled.json", nlohmann::json(all).dump() + "\n");
}

}  // namespace explica::slurm
