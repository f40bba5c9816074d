// Parameter tables shared by several stages and by the matching CLI flags (the train stage and
// `explica train`/`cv -p`), declared once here, and the search's values as a step gave them (its
// tables are search_parameters.cpp's).
#include <algorithm>
#include <limits>
#include <stdexcept>

#include "crf/trainer.hpp"
#include "crf/training_algorithm.hpp"
#include "planner/search/registry.hpp"

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines {

planner::FfTechniques ff_techniques(StageParameters& p) {
  planner::FfTechniques t;
  t.goal_agenda = p.get<bool>("goal_agenda");
  t.added_goal_deletion = p.get<bool>("added_goal_deletion");
  return t;
}

planner::SearchLimits search_limits(StageParameters& p) {
  planner::SearchLimits limits;
  limits.max_expansions = p.get<std::uint64_t>("max_expansions");
  limits.max_evaluations = p.get<std::uint64_t>("max_evaluations");
  limits.time_seconds = p.get<double>("time_limit");
  limits.memory_mb = p.get<std::size_t>("memory_mb");
  return limits;
}

// The numeric trainer options: bounds from the crf layer's one table (crf::trainer_option_ranges),
// defaults from a default TrainerOptions (what the trainer uses when the option is not given);
// only the help texts are the pipelines'.
std::vector<ParameterSpec> trainer_parameters() {
  const crf::TrainerOptions defaults;
  const auto numeric = [&](const std::string& name, const std::string& help) {
    const crf::TrainerOptionRange* r = crf::find_trainer_option_range(name);
    if (!r) throw std::logic_error("trainer option " + name + " has no range in crf::trainer_option_ranges()");
    const std::string default_text = crf::trainer_option_value(defaults, name);
    if (r->integer)
      return integer_parameter(name, static_cast<std::int64_t>(r->min), static_cast<std::uint64_t>(r->max),
                               default_text, help);
    ParameterSpec spec = real_parameter(name, r->min, r->max, default_text, help);
    spec.min_excluded = r->min_excluded;
    spec.max_excluded = r->max_excluded;
    return spec;
  };
  std::vector<std::string> algorithms;
  for (const auto* a : crf::training_algorithms()) {
    algorithms.push_back(a->name());
    for (const auto& alias : a->aliases()) algorithms.push_back(alias);
  }
  std::vector<ParameterSpec> specs = {
      choice_parameter("algorithm", algorithms, crf::trainer_option_value(defaults, "algorithm"),
                       "the training algorithm (crf/training_algorithm.hpp): L-BFGS (OWL-QN with c1), trust-region "
                       "Newton, SGD, averaged perceptron, passive-aggressive, AROW"),
      numeric("c1", "L1 weight (switches to OWL-QN)"),
      numeric("c2", "L2 weight: objective = NLL + c2*|w|^2"),
      numeric("max_iterations", "0 = until a stopping rule fires (default: lbfgs, newton none; l2sgd 1000; ap, pa, "
                                "arow 100 epochs)"),
      numeric("num_memories", "L-BFGS memory"),
      numeric("period", "iterations the delta test looks back"),
      numeric("delta", "stop when (f[k-period]-f[k])/f[k] < delta (l2sgd's default 1e-6)"),
      numeric("epsilon", "stop when |g|/max(1,|w|) < epsilon (ap, pa, arow: the mean loss; default 0)"),
      choice_parameter("linesearch", {"MoreThuente", "Backtracking", "StrongBacktracking"},
                       crf::trainer_option_value(defaults, "linesearch"),
                       "CRFsuite's names, accepted; explica runs its one line search"),
      numeric("max_linesearch", "line-search trials per iteration"),
      numeric("feature.minfreq", "features rarer than this in training are held at 0"),
      numeric("feature.possible_states", "1: every attribute x label pair"),
      numeric("feature.possible_transitions", "1: every label pair"),
      numeric("feature.start_end", "1: START and END transitions"),
      numeric("cg_tolerance", "newton: CG stops at this fraction of the initial residual"),
      choice_parameter("preconditioner", {"cholmod", "none"}, crf::trainer_option_value(defaults, "preconditioner"),
                       "newton: the CG preconditioner"),
  };
  // The options one algorithm declares (crf/training_algorithm.hpp), with its help text.
  for (const auto* a : crf::training_algorithms())
    for (const auto& p : a->parameters())
      if (p.own && !find_parameter(specs, p.name)) {
        std::string help = std::string(a->name()) + ": " + p.help;
        std::replace(help.begin(), help.end(), '\n', ' ');
        specs.push_back(numeric(p.name, help));
      }
  return specs;
}

std::vector<std::string> comma_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(std::move(item));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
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
