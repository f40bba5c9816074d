#include "crf/model_file.hpp"
#include "formats/record_file_reader.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/score.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {

StageKind score_stage_kind() {
  StageKind k;
  k.name = "score";
  k.version = 2;
  k.summary = "label plans with a CRF model: predicted labels, θ, β, and θ*, β* from the plans' own labels";
  k.inputs = {{"plans", "LabeledPlan"}, {"model", "CrfModel"}};
  k.output_type = "Score";
  k.sharding = StageSharding::input_records("plans");  // pure per plan; the model whole
  k.parameters_help = "    (templates and label scheme come from the model file)";
  k.parameters = {
      choice_parameter("explicability", {"eq6"}, "eq6", "the measure F_θ"),
      choice_parameter("predictability", stages::measures::predictability_measure_names(), "eq7",
                       "the measure F_β (eq7-sets: Eq. 7 for set labels, stages/measures/label_measures.hpp)"),
      threads_parameter("0", "workers (0 = one per core; the same bytes for any count)", true),
      boolean_parameter("allow_other_domain", "false",
                        "use a model trained on another domain (refused otherwise: stages/domain_identity.hpp)"),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::ScoreParameters s;
    s.explicability = p.get<std::string>("explicability");
    s.predictability = p.get<std::string>("predictability");
    s.threads = p.get<unsigned>("threads");
    const bool allow_other_domain = p.get<bool>("allow_other_domain");
    p.finish();
    const auto m = load_model_input(run, "score");
    s.templates = m->templates;
    s.scheme = m->scheme;
    s.model_id = m->id;
    const Endpoint& in = run.input("plans");
    auto source = open_source<formats::LabeledPlan>(in);
    ModelDomainCheckedSource checked(*source, *m, allow_other_domain, "score's allow_other_domain = true",
                                     [](const formats::LabeledPlan& l) -> const formats::Problem& { return l.plan.problem; });
    auto sink = progress_sink<formats::Score>(run, "score", expected_records(in));
    stages::score(checked, m->model, *sink, s);
  };
  return k;
}

}  // namespace explica::pipelines
