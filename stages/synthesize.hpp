#pragma once
// The synthesize stage — FF-EXPD (paper Algorithm 1): Problem records in, Plan records out, in
// input order, one worker thread per core, each with its own evaluator; the CRF model is loaded
// once by the caller and shared read-only.
//
// Each plan reaches the robot's full goal G' (the PDDL goal, hidden goals included); the CRF's
// featurizer sees the public goal G (Problem.public_goal), as the human does.  Search: FF 2.3's
// enforced hill climbing (goal agenda, helpful actions, added-goal deletion, the best-first
// fallback when it fails: planner::enforced_hill_climbing), driven by
// stages/explicability_evaluator.hpp (h = kValueScale·h_FF + kValueScale·α·penalty).  With α = 0
// the plan is exactly FF's (planner::solve_task with search "ff" and the same techniques).
//
// Plan.planner = "ff-expd-<mode>-a<α>" (e.g. "ff-expd-theta-a1"), plan_id = problem_id + "/" +
// planner.  wall_seconds stays 0 unless record_wall_time is set, so output bytes depend only on
// inputs and parameters (use expansion/evaluation limits, not time limits).
#include <cstdint>
#include <string>

#include "crf/model.hpp"
#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "planner/search/search.hpp"
#include "stages/explicability_evaluator.hpp"

namespace explica::stages {

struct SynthesizeParameters {
  ExplicabilityObjective objective;
  FeatureTemplates templates;           // must be those the model was trained with
  LabelScheme scheme = LabelScheme::Pair;
  std::string explicability = "eq6";
  std::string predictability = "eq7";
  planner::SearchLimits limits;         // per problem
  planner::FfTechniques techniques;     // FF's goal agenda and added-goal deletion, as for --search ff
  unsigned threads = 0;                 // 0 = hardware threads
  bool record_wall_time = false;
  bool incremental = true;              // false: recompute the CRF on the whole π̄ per node (slow; for checks)

  std::string planner_name() const;     // "ff-expd-theta-a1"
};

// Throws std::invalid_argument for bad parameters and std::runtime_error naming the problem for
// a PDDL error in a record.  Closes `plans`.
void synthesize(formats::RecordSource<formats::Problem>& problems, const crf::Model& model,
                formats::RecordSink<formats::Plan>& plans, const SynthesizeParameters& parameters);

// One problem (what each worker runs).
formats::Plan synthesize_plan(const formats::Problem& problem, const crf::Model& model,
                              const SynthesizeParameters& parameters);

// FF-EXPD on one grounded task: the search synthesize_plan runs, for `explica plan --search
// ff-expd` too (one implementation).  `public_goal` is G (what the featurizer sees), the task's
// goal G'.  Throws std::invalid_argument for bad parameters (alpha < 0, an unknown measure).
planner::SearchResult synthesize_task(const planner::Task& task, const std::vector<std::string>& public_goal,
                                      const crf::Model& model, const SynthesizeParameters& parameters);

}  // namespace explica::stages
