#pragma once
// The permute stage: k object-name permutations of every labeled plan (paper §V.B: "to remove
// the influence of grounding"), so that 23 blocks plans become ~15,000 training samples.
//
// Decisions where the paper is silent:
//  - Names are permuted within each object's role (planner/object_roles.hpp, issue 31): its PDDL
//    type in a typed domain, so every copy stays well typed; in an untyped domain the role
//    inferred from the argument positions the object holds, so a room is never renamed into a
//    robot and tasks named after objects (VISIT-$1) stay the domain's, not one per object.  The
//    domain's constants are never renamed.  roles = types renames within PDDL types only (every
//    object of an untyped domain into every other: the task and label space grows with the
//    number of objects); roles = inferred refines the types of a typed domain by roles too.
//  - The problem is re-printed from its parse with the new names (planner/pddl/problem_writer),
//    the plan's actions, public and hidden goals renamed alike, attribute values renamed token by
//    token (a layout JSON keeps pointing at the right cells).  Labels are copied unchanged: a
//    human's reading of a plan does not depend on what the objects are called.
//  - Copies are distinct from each other and from the original; when a problem has fewer
//    distinct permutations than k, all of them are written (and no more).
//  - Each copy's problem_id is "<id>~p<n>"; its group_id is the source's group (or its
//    problem_id), so grouped cross-validation never splits one source across folds.
//  - Draws come from std::mt19937_64 seeded by (seed, hash of the source plan id), with
//    portable draws: the same seed gives the same copies on every platform, whatever order
//    the plans arrive in.
#include <cstdint>
#include <string>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"

namespace explica::stages {

enum class PermuteRoles { automatic, types, inferred };  // auto: types if declared, else inferred

struct PermuteParameters {
  std::uint32_t per_plan = 10;   // k
  PermuteRoles roles = PermuteRoles::automatic;
  std::uint64_t seed = 1;
  bool keep_original = true;     // also pass the source plan through
};

struct PermuteSummary {
  // The roles of the first plan's problem, for the log: "roles inferred (untyped domain): ball
  // {ball1 ball2 ...}, room {rooma roomb}, ..."; empty when there was no plan.
  std::string roles;
};

PermuteSummary permute(formats::RecordSource<formats::LabeledPlan>& plans,
                       formats::RecordSink<formats::LabeledPlan>& out, const PermuteParameters& parameters);

}  // namespace explica::stages
