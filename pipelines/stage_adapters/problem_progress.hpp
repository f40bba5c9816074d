#pragma once
// Progress and warnings of the stages that search problem by problem (solve, synthesize,
// candidates; issue 31): a search that stops at a limit is a warning naming the problem, the
// search and the limit, printed when that problem's output is written; every two seconds at most
// a line "[candidates] 3/12 problems done, 1 unsolved, working on p04" (the first problem whose
// output is not written yet: outputs are written in input order); and a closing line with the
// counts.  The stages stay pure: they report through their records (Plan.status, the
// search.limit attribute) or a callback, and this prints.
#include <fmt/core.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"

namespace explica::pipelines {

class ProblemProgress {
 public:
  ProblemProgress(std::string label, std::optional<std::uint64_t> total)
      : label_(std::move(label)), total_(total), last_(Clock::now()) {}

  // A problem was read (it will be worked on).
  void started(const std::string& problem_id) {
    const std::lock_guard lock(mutex_);
    pending_.push_back(problem_id);
  }
  // The oldest pending problem's output was written.
  void finished(bool solved, const std::vector<std::string>& warnings) {
    const std::lock_guard lock(mutex_);
    if (!pending_.empty()) pending_.pop_front();
    ++done_;
    if (!solved) ++unsolved_;
    for (const auto& w : warnings) fmt::print(stderr, "[{}] warning: {}\n", label_, w);
    const auto now = Clock::now();
    if (now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    fmt::print(stderr, "[{}] {}{} problems done, {} unsolved{}\n", label_, done_,
               total_ ? "/" + std::to_string(*total_) : std::string(), unsolved_,
               pending_.empty() ? std::string() : ", working on " + pending_.front());
  }
  std::uint64_t done() const { return done_; }
  std::uint64_t unsolved() const { return unsolved_; }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  std::optional<std::uint64_t> total_;
  std::mutex mutex_;
  std::deque<std::string> pending_;
  std::uint64_t done_ = 0, unsolved_ = 0;
  Clock::time_point last_;
};

// The problems a stage reads, each announced to `progress` as it is read.
class ProblemProgressSource final : public formats::RecordSource<formats::Problem> {
 public:
  ProblemProgressSource(formats::RecordSource<formats::Problem>& inner, ProblemProgress& progress)
      : inner_(inner), progress_(progress) {}
  bool next(formats::Problem& problem) override {
    if (!inner_.next(problem)) return false;
    progress_.started(problem.problem_id);
    return true;
  }

 private:
  formats::RecordSource<formats::Problem>& inner_;
  ProblemProgress& progress_;
};

// The plans of solve or synthesize (one per problem): each written plan finishes a problem; one
// that is not solved is a warning with the search and, for a limit, the limit (the search.limit
// attribute stages::record_search_result sets).
class PlanOutcomeSink final : public formats::RecordSink<formats::Plan> {
 public:
  PlanOutcomeSink(std::unique_ptr<formats::RecordSink<formats::Plan>> inner, ProblemProgress& progress)
      : inner_(std::move(inner)), progress_(progress) {}
  void put(const formats::Plan& plan) override {
    inner_->put(plan);
    std::vector<std::string> warnings;
    if (plan.status != "solved") {
      std::string why = plan.status;
      for (const auto& kv : plan.problem.attributes)
        if (kv.key == "search.limit") why = "stopped at " + kv.value;
      warnings.push_back("problem " + plan.problem.problem_id + ": " + plan.planner + " " + why + "; no plan");
    }
    progress_.finished(plan.status == "solved", warnings);
  }
  void close() override { inner_->close(); }

 private:
  std::unique_ptr<formats::RecordSink<formats::Plan>> inner_;
  ProblemProgress& progress_;
};

}  // namespace explica::pipelines
