#pragma once
// Maps a record stream through `transform` on `workers` threads and writes the results in input
// order: a window of at most 2 x workers records in flight, emitted from its front, so memory
// stays flat however long the stream.  The first exception a job throws is rethrown, in input
// order, after the workers stopped.  The solve, synthesize, featurize, label and score stages
// share it.  Does not close the sink.
//
// ordered_parallel_map_with_state gives each worker its own state, made by `make_state()` on the
// calling thread before the workers start, and calls transform(state, input): caches that are
// not thread-safe (grounded tasks, a labeler's distance tables) stay per worker, unlocked.  The
// output must not depend on which worker ran a record, so state may only hold what is a pure
// function of the input (a cache), never a running count.
#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "formats/record_stream.hpp"

namespace explica::stages {

template <class In, class Out, class MakeState, class Transform>
void ordered_parallel_map_with_state(formats::RecordSource<In>& in, formats::RecordSink<Out>& out, unsigned workers,
                                     MakeState make_state, Transform transform) {
  struct Job {
    In input;
    Out output;
    bool done = false;
    std::exception_ptr error;
  };
  if (workers == 0) workers = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t window_capacity = 2 * static_cast<std::size_t>(workers);

  std::mutex mutex;
  std::condition_variable work_ready, job_done;
  std::deque<std::unique_ptr<Job>> window;  // jobs in input order; front is the next to emit
  std::uint64_t window_base = 0;            // input index of window.front()
  std::uint64_t next_job = 0;               // input index of the next job to start
  bool stopping = false;

  using State = decltype(make_state());
  std::vector<State> states;
  states.reserve(workers);
  for (unsigned i = 0; i < workers; ++i) states.push_back(make_state());

  auto worker = [&](unsigned index) {
    State& state = states[index];
    for (;;) {
      Job* job = nullptr;
      {
        std::unique_lock lock(mutex);
        work_ready.wait(lock, [&] { return stopping || next_job < window_base + window.size(); });
        if (stopping) return;
        job = window[static_cast<std::size_t>(next_job - window_base)].get();
        ++next_job;
      }
      try {
        job->output = transform(state, job->input);
      } catch (...) {
        job->error = std::current_exception();
      }
      {
        std::lock_guard lock(mutex);
        job->done = true;
      }
      job_done.notify_all();
    }
  };

  std::vector<std::thread> threads;
  auto stop_all = [&] {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    work_ready.notify_all();
    for (auto& t : threads) t.join();
    threads.clear();
  };
  for (unsigned i = 0; i < workers; ++i) threads.emplace_back(worker, i);

  try {
    bool input_done = false;
    for (;;) {
      while (!input_done) {
        {
          std::lock_guard lock(mutex);
          if (window.size() >= window_capacity) break;
        }
        auto job = std::make_unique<Job>();
        if (!in.next(job->input)) {
          input_done = true;
          break;
        }
        {
          std::lock_guard lock(mutex);
          window.push_back(std::move(job));
        }
        work_ready.notify_one();
      }
      std::unique_ptr<Job> front;
      {
        std::unique_lock lock(mutex);
        if (window.empty()) break;
        job_done.wait(lock, [&] { return window.front()->done; });
        front = std::move(window.front());
        window.pop_front();
        ++window_base;
      }
      if (front->error) std::rethrow_exception(front->error);
      out.put(front->output);
    }
  } catch (...) {
    stop_all();
    throw;
  }
  stop_all();
}

template <class In, class Out, class Transform>
void ordered_parallel_map(formats::RecordSource<In>& in, formats::RecordSink<Out>& out, unsigned workers,
                          Transform transform) {
  struct NoState {};
  ordered_parallel_map_with_state(in, out, workers, [] { return NoState{}; },
                                  [&](NoState&, const In& input) { return transform(input); });
}

}  // namespace explica::stages
