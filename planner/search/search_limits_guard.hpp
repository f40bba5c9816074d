#pragma once
// Shared by the searches: checks the limits and keeps the counters, so that EHC's fallback
// continues under the same budget.
#include <chrono>
#include <optional>
#include <string>

#include "planner/search/search.hpp"

namespace explica::planner::detail {

class LimitGuard {
 public:
  explicit LimitGuard(const SearchLimits& limits) : limits_(limits), start_(std::chrono::steady_clock::now()) {}

  // Reason a limit is reached ("time", "memory", "expansions", "evaluations"), or nullopt.
  std::optional<std::string> exceeded(std::size_t search_bytes) {
    if (limits_.max_expansions && counters.expansions >= limits_.max_expansions) return "expansions";
    if (limits_.max_evaluations && counters.evaluations >= limits_.max_evaluations) return "evaluations";
    if (limits_.memory_mb && search_bytes > limits_.memory_mb * 1024 * 1024) return "memory";
    if (limits_.time_seconds > 0 && (++time_probe_ & 63) == 0 && elapsed() > limits_.time_seconds) return "time";
    return std::nullopt;
  }
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  SearchCounters counters;

 private:
  SearchLimits limits_;
  std::chrono::steady_clock::time_point start_;
  unsigned time_probe_ = 0;
};

// Internal entry points that share one guard (EHC falls back to GBFS under its budget).
SearchResult greedy_best_first(const Task& task, Evaluator& evaluator, const GbfsOptions& options, LimitGuard& guard);

}  // namespace explica::planner::detail
