// The search's parameter tables (search_parameters.hpp): the stages that plan and `explica plan`.
#include "pipelines/stage_adapters/search_parameters.hpp"

#include <limits>
#include <stdexcept>

#include "planner/search/registry.hpp"

namespace explica::pipelines {

// Decision (issue 31): every search a pipeline runs is bounded by default.  The expansion and
// evaluation limits are deterministic and meant to bind first, so outputs stay byte-identical
// across machines; the time limit is a safety net (a run it stops depends on the machine's speed,
// and the stage's warning says so by naming time_limit); memory counts the search's own tables
// (deterministic too).  0 still means none.
std::vector<ParameterSpec> search_limit_parameters(const SearchLimitDefaults& d, const std::string& per) {
  constexpr auto any = std::numeric_limits<std::uint64_t>::max();
  return {
      integer_parameter("max_expansions", 0, any, d.max_expansions, "deterministic expansion limit " + per + " (0 = none)"),
      integer_parameter("max_evaluations", 0, any, d.max_evaluations,
                        "deterministic evaluation limit " + per + " (0 = none)"),
      real_parameter("time_limit", 0, 1e9, d.time_limit,
                     "seconds " + per + ", a safety net (0 = none; not reproducible when it binds)"),
      integer_parameter("memory_mb", 0, std::uint64_t{1} << 20, d.memory_mb,
                        "limit in MB of the search's tables " + per +
                            ", and apart of grounding's (0 = none for the search; for grounding a quarter of physical "
                            "memory, at most 4096 MB); at most 1 TB, so that MB -> bytes cannot overflow"),
  };
}

std::vector<ParameterSpec> search_parameters() {
  std::vector<ParameterSpec> specs = {
      choice_parameter("search", planner::search_names(), "ff", "the search (planner/search/registry.hpp)"),
      choice_parameter("heuristic", planner::heuristic_names(), "search's default",
                       "the heuristic (ff; lmcut for astar)"),
      boolean_parameter("goal_agenda", "true", "ff: FF 2.3's goal agenda, one climb per entry (false: the whole goal at once)"),
      boolean_parameter("added_goal_deletion", "true",
                        "ff: prune a state whose relaxed plan deletes the goal its last action added"),
  };
  for (auto& spec : search_limit_parameters(kProblemSearchLimits, "per problem")) specs.push_back(std::move(spec));
  specs.push_back(threads_parameter("0", "workers (0 = one per core)", true));
  return specs;
}

std::vector<ParameterSpec> explicable_objective_parameters() {
  return {
      choice_parameter("mode", {"theta", "beta", "both"}, "theta", "what the CRF term penalises"),
      real_parameter("alpha", 0, 1e6, "1", "weight of the CRF term in plan steps"),
  };
}

const ParameterSpec& parameter_named(const std::vector<ParameterSpec>& specs, const std::string& name) {
  if (const ParameterSpec* spec = find_parameter(specs, name)) return *spec;
  throw std::logic_error("no parameter '" + name + "' in the table");
}

}  // namespace explica::pipelines
