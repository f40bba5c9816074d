#include <fmt/core.h>

#include "crf/model_file.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/stage_adapters/problem_progress.hpp"
#include "stages/synthesize.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {

StageKind synthesize_stage_kind() {
  StageKind k;
  k.name = "synthesize";
  k.version = 2;  // 2: bounded by default; a plan stopped at a limit names it (search.limit); FF 2.3's goal agenda, added-goal deletion and loop cutting
  k.summary = "FF-EXPD: plan every problem for its full goal G' with h = h_FF + α · predicted inexplicable actions";
  k.inputs = {{"problems", "Problem"}, {"model", "CrfModel"}};
  k.output_type = "Plan";
  k.sharding = StageSharding::input_records("problems");  // FF-EXPD per problem; the model whole
  k.parameters_help =
      "    (h = 1000·h_FF + round(1000·α·penalty), penalty = N(1−θ), (N+1)(1−β) or their mean; α = 0 is FF)\n"
      "    (templates and label scheme come from the model file)";
  k.parameters = explicable_objective_parameters();  // mode, alpha
  k.parameters.insert(k.parameters.end(), {
      choice_parameter("explicability", {"eq6"}, "eq6", "the measure F_θ"),
      choice_parameter("predictability", {"eq7"}, "eq7", "the measure F_β"),
      boolean_parameter("allow_other_domain", "false",
                        "use a model trained on another domain (refused otherwise: stages/domain_identity.hpp)"),
  });
  for (auto& spec : search_parameters())
    if (spec.name != "search" && spec.name != "heuristic") k.parameters.push_back(spec);
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::SynthesizeParameters s;
    try {
      s.objective.mode = stages::parse_explicability_mode(p.get<std::string>("mode"));
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("synthesize: ") + e.what());
    }
    s.objective.alpha = p.get<double>("alpha");
    s.explicability = p.get<std::string>("explicability");
    s.predictability = p.get<std::string>("predictability");
    s.limits = search_limits(p);
    s.techniques = ff_techniques(p);
    s.threads = p.get<unsigned>("threads");
    const bool allow_other_domain = p.get<bool>("allow_other_domain");
    p.finish();
    const auto m = load_model_input(run, "synthesize");
    s.templates = m->templates;
    s.scheme = m->scheme;
    const Endpoint& in = run.input("problems");
    auto source = open_source<formats::Problem>(in);
    ProblemProgress progress("synthesize", expected_records(in));
    ModelDomainCheckedSource checked(*source, *m, allow_other_domain, "synthesize's allow_other_domain = true",
                                     [](const formats::Problem& problem) -> const formats::Problem& { return problem; });
    ProblemProgressSource announced(checked, progress);
    PlanOutcomeSink sink(open_sink<formats::Plan>(run.output, run.header_parameters), progress);
    try {
      stages::synthesize(announced, m->model, sink, s);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("synthesize: ") + e.what());
    }
    fmt::print(stderr, "[synthesize] {} problems, {} unsolved (within the limits)\n", progress.done(),
               progress.unsolved());
  };
  return k;
}

}  // namespace explica::pipelines
