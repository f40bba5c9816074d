#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/select.hpp"

namespace explica::pipelines {

StageKind select_stage_kind() {
  StageKind k;
  k.name = "select";
  k.version = 1;
  k.summary = "choose one plan per candidate set: EXPD-SELECT (predicted θ/β), ORACLE-SELECT (θ*/β*), RAND-SELECT";
  k.inputs = {{"scores", "Score"}};
  k.output_type = "Selection";
  k.sharding = StageSharding::whole();  // groups scores by candidate set across records
  k.parameters = {
      choice_list_parameter("by", {}, {"theta", "beta"}, "theta", "what expd and oracle maximise"),
      choice_list_parameter("methods", {}, {"expd", "oracle", "rand"}, "expd,oracle,rand", "the selection methods"),
      seed_parameter("1", "rand's seed"),
  };
  k.parameters_help =
      "    (a set's candidates must arrive contiguously; ties: shorter plan, lower cost, smaller plan_id)";
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::SelectParameters s;
    s.by = comma_list(p.get<std::string>("by"));
    s.methods = comma_list(p.get<std::string>("methods"));
    s.seed = p.get<std::uint64_t>("seed");
    p.finish();
    const Endpoint& in = run.input("scores");
    auto source = open_source<formats::Score>(in);
    auto sink = progress_sink<stages::Selection>(run, "select", std::nullopt);
    try {
      stages::select(*source, *sink, s);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("select: ") + e.what());
    }
  };
  return k;
}

}  // namespace explica::pipelines
