#pragma once
// Independent jobs 0 .. count-1 on `threads` workers (0 = one per core), each job writing only
// its own result slot, so the results are the same for any thread count: cv's trainings, the
// select_for_labeling stage's (repetition, strategy) runs, the uncertainty of a pool's plans.
// Every job runs even when one fails; the first failure by job index is rethrown once all have
// stopped.  `on_done` (optional) is called after each job, under a lock, with (done, count):
// progress display only.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace explica::stages {

template <class Job>
void for_each_job(std::size_t count, unsigned threads, Job job,
                  const std::function<void(std::size_t done, std::size_t count)>& on_done = nullptr) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, count));
  std::vector<std::exception_ptr> errors(count);
  std::atomic<std::size_t> next{0};
  std::mutex progress;
  std::size_t done = 0;
  auto worker = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < count;) {
      try {
        job(k);
      } catch (...) {
        errors[k] = std::current_exception();
      }
      if (on_done) {
        std::lock_guard lock(progress);
        on_done(++done, count);
      }
    }
  };
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace explica::stages
