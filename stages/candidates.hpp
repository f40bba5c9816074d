#pragma once
// The candidates stage: Problem records in, up to K distinct valid plans per problem out (Plan
// records), made with explica's own searches, for the selection experiments (select, fig4) on
// any domain the planner reads.
//
// Attempts per problem, in this fixed order until K distinct plans are found or `attempts` are
// spent (every attempt is deterministic given the seed):
//   round 0   each search of `searches` (ff, gbfs, astar) on the task as grounded: the plans
//             `explica plan` and the solve stage make;
//   round r   each search again on the task with its operators permuted by a seeded shuffle
//   (r >= 1)  (planner::Task::with_operator_order): the searches break ties by operator id, so
//             this is the same search with another tie-breaking, seed derived_seed(seed,
//             FNV-1a(problem_id) + r * |searches| + s); then, when `detours` is on, one detour:
//             an intermediate subgoal first — a fluent atom false initially, in no goal atom,
//             that some operator adds, drawn from the same seeded stream — planned to with FF,
//             then FF from where it ends to the goal; the two legs joined.
// A plan equal (action for action) to one already found is dropped; every plan kept is checked
// against the task with the validator (a plan that does not reach the goal is dropped, which
// cannot happen to the searches' own plans).
//
// Limits apply to each search call (`limits`; the stage's defaults bound every call, so no
// problem runs unbounded).  A search that stops at a limit on a problem is skipped for the rest
// of that problem (its tie-breaking rounds would stop at the same limit again; a detour, made
// of FF calls, is skipped once FF stopped at one), and the problem's CandidateSet says so in a
// warning naming the problem, the search and the limit.  Decision: the expansion and evaluation
// limits are deterministic and bind first with the defaults; the time limit is a safety net that
// makes the output depend on the machine when it binds (the warning says which limit it was).
//
// Output: the problem's plans in the order found, plan_id = problem_id + "/c" + k (k = 1..),
// Plan.planner = the attempt that made it ("ff", "gbfs-ff", "astar-lmcut", "gbfs-ff tie=2" for
// round 2's permutation, "detour (at ball1 rooma) + ff"), Plan.cost its cost, and the problem's
// attributes candidate_set = problem_id (so score and select treat them as one set) and
// candidates.searches = every attempt of the problem with its outcome, one a line ("ff: plan 1",
// "astar-lmcut: limit max_expansions = 20000", "gbfs-ff tie=1: duplicate of plan 2").  A problem
// for which no attempt finds a plan gives one record whose status is round 0's first outcome
// ("unsolvable" or "limit"), so later stages count it.  Problems are solved on `threads` workers
// (stages/ordered_parallel_map.hpp); output in input order, the same bytes for any count.
//
// What the set is biased towards (say so when reporting selection on it): near-optimal plans in
// the styles of the three searches (FF's hill-climbing, GBFS's greedy, A*'s optimal), which on
// many tasks coincide or differ only in the order of independent actions — the set is often
// smaller than K — and longer plans of one kind only: a detour to a single atom and back, never
// a plan that interleaves the tasks in an unusual but efficient way.  It is not a uniform sample
// of the valid plans, nor of the plans a person would make.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "planner/search/registry.hpp"
#include "planner/search/search.hpp"

namespace explica::stages {

inline constexpr std::string_view kCandidateSearchesAttribute = "candidates.searches";

struct CandidatesParameters {
  unsigned count = 4;                                     // K
  std::vector<std::string> searches = planner::search_names();  // every search of the registry
  bool detours = true;
  unsigned attempts = 16;                                 // searches tried per problem at most
  std::uint64_t seed = 1;
  planner::SearchLimits limits;                           // per search call
  unsigned threads = 0;                                   // 0 = one per core
};

// The outcome of one problem: its plans (or the one unsolved record) and a warning per search
// that stopped at a limit there ("problem p04: astar-lmcut stopped at max_expansions = 20000;
// skipped for this problem").
struct CandidateSet {
  std::vector<formats::Plan> plans;
  std::vector<std::string> warnings;
};

struct CandidatesSummary {
  std::uint64_t problems = 0;
  std::uint64_t plans = 0;
  std::uint64_t short_sets = 0;  // problems with fewer than K plans found
  std::uint64_t unsolved = 0;    // problems with none
  std::uint64_t limited = 0;     // (problem, search) pairs skipped at a limit
};

// Called once per problem, in input order, after its set is written (progress and warnings).
using CandidateSetDone = std::function<void(const CandidateSet&, const CandidatesSummary& so_far)>;

// Throws std::invalid_argument for a bad parameter (an unknown search, count 0) and
// std::runtime_error naming the problem for a PDDL error.
CandidatesSummary candidates(formats::RecordSource<formats::Problem>& problems, formats::RecordSink<formats::Plan>& out,
                             const CandidatesParameters& parameters, const CandidateSetDone& done = {});

// The candidate plans of one problem (what each worker runs).
CandidateSet candidate_set(const formats::Problem& problem, const CandidatesParameters& parameters);
std::vector<formats::Plan> candidate_plans(const formats::Problem& problem, const CandidatesParameters& parameters);

}  // namespace explica::stages
