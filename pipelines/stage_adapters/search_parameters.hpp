#pragma once
// The search's parameter tables, shared by the stages that plan (solve, candidates, synthesize)
// and by `explica plan`'s flags: declared once here.  Apart from adapter_list.hpp (and from
// reading a step's values, shared_parameters.cpp) so that the planning front of the `explica`
// binary (pipelines/main.cpp) links these tables without the stage catalog and what it pulls in
// (DDS, OpenSSL, SuiteSparse): a linker takes whole object files.
#include <string>
#include <vector>

#include "pipelines/catalog/parameter_spec.hpp"

namespace explica::pipelines {

// search, heuristic, goal_agenda, added_goal_deletion, the limits per problem, threads: the
// solve stage's parameters (synthesize takes them but search and heuristic).
std::vector<ParameterSpec> search_parameters();
// The four limits alone, with their defaults (text) and what they bound ("per problem", "per
// search call"): solve and synthesize bound each problem, candidates each search call.
struct SearchLimitDefaults {
  std::string max_expansions, max_evaluations, time_limit, memory_mb;
};
inline const SearchLimitDefaults kProblemSearchLimits{"0", "200000", "30", "2048"};
inline const SearchLimitDefaults kCandidateSearchLimits{"5000", "50000", "10", "1024"};
std::vector<ParameterSpec> search_limit_parameters(const SearchLimitDefaults& defaults, const std::string& per);
// FF-EXPD's objective: mode (theta, beta, both) and alpha (synthesize, explica plan --search ff-expd).
std::vector<ParameterSpec> explicable_objective_parameters();
// The spec `name` of `specs` (a table above); a missing name is a std::logic_error.
const ParameterSpec& parameter_named(const std::vector<ParameterSpec>& specs, const std::string& name);

}  // namespace explica::pipelines
