// Parameter tables shared by several stages and by the matching CLI flags (solve and synthesize
// search limits, `explica plan`; train stage, `explica train`/`cv -p`): declared once here.
#include <limits>

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines {

std::vector<ParameterSpec> search_parameters() {
  constexpr auto any = std::numeric_limits<std::uint64_t>::max();
  return {
      choice_parameter("search", {"ff", "gbfs", "astar"}, "ff", "the search"),
      choice_parameter("heuristic", {"ff", "add", "max", "lmcut", "blind"}, "search's default",
                       "the heuristic (ff; lmcut for astar)"),
      integer_parameter("max_expansions", 0, any, "0", "deterministic expansion limit (0 = none)"),
      integer_parameter("max_evaluations", 0, any, "0", "deterministic evaluation limit (0 = none)"),
      real_parameter("time_limit", 0, 1e9, "0", "seconds (0 = none; not reproducible)"),
      integer_parameter("memory_mb", 0, std::uint64_t{1} << 20, "0",
                        "limit in MB of the search's tables, and apart of grounding's (0 = none for the search; "
                        "for grounding a quarter of physical memory, at most 4096 MB); at most 1 TB, so that MB -> "
                        "bytes cannot overflow"),
      threads_parameter("0", "workers (0 = one per core)", true),
  };
}

std::vector<ParameterSpec> trainer_parameters() {
  constexpr auto int_max = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
  return {
      choice_parameter("algorithm", {"lbfgs", "newton"}, "lbfgs", "L-BFGS (OWL-QN with c1) or trust-region Newton"),
      real_parameter("c1", 0, 1e9, "0", "L1 weight (switches to OWL-QN)"),
      real_parameter("c2", 0, 1e9, "1", "L2 weight: objective = NLL + c2*|w|^2"),
      integer_parameter("max_iterations", 0, int_max, "0", "0 = until a stopping rule fires"),
      integer_parameter("num_memories", 1, 100, "6", "L-BFGS memory"),
      integer_parameter("period", 1, 1'000'000, "10", "iterations the delta test looks back"),
      real_parameter("delta", 0, 1, "1e-5", "stop when (f[k-period]-f[k])/f[k] < delta"),
      real_parameter("epsilon", 0, 1, "1e-5", "stop when |g|/max(1,|w|) < epsilon"),
      integer_parameter("max_linesearch", 1, 1000, "20", "line-search trials per iteration"),
      integer_parameter("feature.possible_states", 0, 1, "0", "1: every attribute x label pair"),
      integer_parameter("feature.possible_transitions", 0, 1, "1", "1: every label pair"),
      integer_parameter("feature.start_end", 0, 1, "1", "1: START and END transitions"),
      real_parameter("cg_tolerance", 0, 1, "0.1", "newton: CG stops at this fraction of the initial residual"),
      choice_parameter("preconditioner", {"cholmod", "none"}, "cholmod", "newton: the CG preconditioner"),
  };
}

void set_checked_trainer_option(crf::TrainerOptions& options, const std::string& name, const std::string& value,
                                const std::string& where) {
  static const auto specs = trainer_parameters();
  if (const auto* spec = find_parameter(specs, name)) {
    const auto parsed = parameter_value_from_text(value);
    if (const auto why = spec->problem(parsed))
      throw cli::InputError(where + ", parameter '" + name + "' = " + shown_value(parsed) + ": " + *why);
  }
  try {
    crf::set_trainer_option(options, name, value);
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(e.what());
  }
}

}  // namespace explica::pipelines
