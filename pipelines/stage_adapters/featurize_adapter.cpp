#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/featurize.hpp"

namespace explica::pipelines {

StageKind featurize_stage_kind() {
  StageKind k;
  k.name = "featurize";
  k.version = 2;
  k.summary = "labeled plans -> CRF feature sequences (one item per action, a_0 = START)";
  k.inputs = {{"plans", "LabeledPlan"}};
  k.output_type = "FeatureSequence";
  k.parameters = {
      choice_list_parameter("templates", {"paper", "ours"},
                            {"action", "action_args", "state", "added", "deleted", "lifted", "goal_progress",
                             "optimal_progress", "targets"},
                            "paper", "the feature templates"),
      choice_parameter("label_scheme", {"pair", "current"}, "pair", "pair (current>next) or current"),
      threads_parameter("0", "workers (0 = one per core; the same bytes for any count)", true),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::FeaturizeParameters s;
    try {
      s.templates = stages::FeatureTemplates::parse(p.get<std::string>("templates", "paper"));
      s.scheme = stages::parse_label_scheme(p.get<std::string>("label_scheme", "pair"));
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("featurize: ") + e.what());
    }
    s.threads = p.get<unsigned>("threads", 0);
    p.finish();
    const Endpoint& in = run.input("plans");
    auto source = open_source<formats::LabeledPlan>(in);
    auto sink = progress_sink<formats::FeatureSequence>(run, "featurize", expected_records(in));
    stages::featurize(*source, *sink, s);
  };
  return k;
}

}  // namespace explica::pipelines
