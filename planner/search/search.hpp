#pragma once
// Search algorithms over a grounded Task, each driven by any Evaluator (evaluator.hpp):
//   enforced_hill_climbing  FF 2.3's EHC: breadth-first search on plateaus over helpful actions,
//                           per goal agenda entry, with added-goal deletion and a complete
//                           best-first fallback when it gets stuck;
//   greedy_best_first       eager GBFS; with preferred operators, FD's dual open list with boosting;
//   astar                   A* (f = g + h, ties to lower h, then FIFO), reopening closed nodes;
//                           cost-optimal with an admissible evaluator such as LM-cut.
// Determinism: successors are generated in operator-id order and open lists break ties FIFO,
// so the same task and configuration give the same plan.  Expansion and evaluation limits are
// deterministic; time and memory limits are not.
#include <cstdint>
#include <string>
#include <vector>

#include "planner/search/evaluator.hpp"
#include "planner/task.hpp"

namespace explica::planner {

struct SearchLimits {
  double time_seconds = 0;           // 0: none
  std::size_t memory_mb = 0;         // 0: none; counts the search's own tables, not the whole process
  std::uint64_t max_expansions = 0;  // 0: none
  std::uint64_t max_evaluations = 0; // 0: none
};

enum class SearchStatus { solved, unsolvable, limit };
const char* to_string(SearchStatus s);  // "solved", "unsolvable", "limit"

struct SearchCounters {
  std::uint64_t expansions = 0;
  std::uint64_t evaluations = 0;
  std::uint64_t generated = 0;
  double wall_seconds = 0;
};

struct SearchResult {
  SearchStatus status = SearchStatus::limit;
  std::vector<OperatorId> plan;
  std::int64_t cost = 0;
  SearchCounters counters;
  std::string limit_reached;  // "time", "memory", "expansions", "evaluations" when status is limit
  std::string note;           // e.g. "ehc failed at h=5; best-first fallback"
  std::int64_t initial_h = 0;
};

// FF 2.3's two goal-handling techniques (Hoffmann & Nebel 2001, §8), both on as in FF 2.3:
// `explica plan --no-goal-agenda / --no-added-goal-deletion`, stage parameters goal_agenda and
// added_goal_deletion (solve, candidates, synthesize).
struct FfTechniques {
  bool goal_agenda = true;          // goal_agenda.hpp: one climb per agenda entry
  bool added_goal_deletion = true;  // prune a state whose relaxed plan deletes the goal just added
};

struct EhcOptions {
  SearchLimits limits;
  FfTechniques techniques;
  bool helpful_actions_only = true;  // FF: expand only helpful actions during EHC
  bool fallback = true;              // FF: complete best-first search when EHC fails
  // One breadth-first search evaluating more states than this counts as EHC failing (0: never, as
  // in FF 2.3).  The default keeps FF's behaviour on ordinary plateaus and on blocks 9-0's
  // (146,624 evaluations in FF 2.3, 146,642 here: the same 30-step plan) and bounds the huge ones
  // (blocks 15-0, which FF 2.3 does not solve in 300 s), after which the complete best-first
  // fallback is far quicker.  Deterministic.
  std::uint64_t max_plateau_evaluations = 200000;
};

struct GbfsOptions {
  SearchLimits limits;
  bool use_preferred = true;           // dual open list on the evaluator's preferred operators
  std::int64_t preferred_boost = 1000; // FD's boost on progress
};

struct AstarOptions {
  SearchLimits limits;
};

SearchResult enforced_hill_climbing(const Task& task, Evaluator& evaluator, const EhcOptions& options = {});
SearchResult greedy_best_first(const Task& task, Evaluator& evaluator, const GbfsOptions& options = {});
SearchResult astar(const Task& task, Evaluator& evaluator, const AstarOptions& options = {});

}  // namespace explica::planner
