#pragma once
// The solve stage: Problem records in, Plan records out, in input order, one worker thread per
// core.  Plan.plan_id = problem_id + "/" + configuration name ("ff", "gbfs-ff", "astar-lmcut");
// Plan.status is "solved", "unsolvable" or "limit"; statistics count expansions, evaluations and
// generated states.  wall_seconds stays 0 unless record_wall_time is set, so that output records
// are byte-reproducible (use expansion/evaluation limits, not time limits, for reproducible runs).
// Streams: at most a few records per worker are held at once.
#include <cstdint>
#include <string>
#include <string_view>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "planner/search/search.hpp"
#include "planner/task.hpp"

namespace explica::stages {

struct SolveParameters {
  std::string search = "ff";          // a search of planner/search/registry.hpp
  std::string heuristic;              // "" = the search's default (ff; lmcut for astar)
  planner::SearchLimits limits;       // per problem
  planner::FfTechniques techniques;   // ff: goal agenda, added-goal deletion
  unsigned threads = 0;               // 0 = hardware threads
  bool record_wall_time = false;
  bool public_goal = false;           // plan for Problem.public_goal (the human's G) instead of the PDDL goal
};

// Throws std::invalid_argument for a bad configuration and std::runtime_error naming the problem
// for a PDDL error in a record.
void solve(formats::RecordSource<formats::Problem>& problems, formats::RecordSink<formats::Plan>& plans,
           const SolveParameters& parameters);

// Solves one problem record (what each worker runs).
formats::Plan solve_problem(const formats::Problem& problem, const SolveParameters& parameters);

// What solve and synthesize share.  The task of a problem record; throws std::runtime_error
// naming the problem for a PDDL error.
planner::Task load_problem_task(const formats::Problem& problem);
// A search's outcome in a Plan record: status, actions and cost when solved, the counters; when
// the search stopped at a limit, the problem attribute search.limit = limit_setting(...).
void record_search_result(const planner::Task& task, const planner::SearchResult& result,
                          const planner::SearchLimits& limits, bool record_wall_time, formats::Plan& plan);

// The limit a search stopped at, as the stage parameter that sets it: "max_expansions = 20000",
// "max_evaluations = 200000", "memory_mb = 512", "time_limit = 20 s" (the planner's
// SearchResult::limit_reached, e.g. "expansions"); "a limit (ehc-failed)" for another reason.
std::string limit_setting(const planner::SearchResult& result, const planner::SearchLimits& limits);
inline constexpr std::string_view kSearchLimitAttribute = "search.limit";

}  // namespace explica::stages
