#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/permute.hpp"

namespace explica::pipelines {

StageKind permute_stage_kind() {
  StageKind k;
  k.name = "permute";
  // 2: the domain's constants are no longer renamed (version 1 exchanged them with objects of
  // their type, which changed what a copy means).  3: labels naming tasks made from objects (a
  // tasks file's NAME-$k) are renamed with those objects (rover and blocks copies are unchanged).
  k.version = 3;
  k.summary = "k object-name permutations per labeled plan (within types; labels unchanged; group kept)";
  k.inputs = {{"plans", "LabeledPlan"}};
  k.output_type = "LabeledPlan";
  k.sharding = StageSharding::input_records("plans");  // seeds from (seed, plan_id)
  k.parameters = {
      integer_parameter("per_plan", 0, 10'000, "10", "k: permutations per plan"),
      seed_parameter(),
      boolean_parameter("keep_original", "true", "also pass the plan itself"),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::PermuteParameters s;
    s.per_plan = p.get<std::uint32_t>("per_plan");
    s.seed = p.get<std::uint64_t>("seed");
    s.keep_original = p.get<bool>("keep_original");
    p.finish();
    const Endpoint& in = run.input("plans");
    auto source = open_source<formats::LabeledPlan>(in);
    const auto n = expected_records(in);
    auto sink = progress_sink<formats::LabeledPlan>(
        run, "permute", n ? std::optional<std::uint64_t>(*n * (s.per_plan + (s.keep_original ? 1 : 0))) : std::nullopt);
    stages::permute(*source, *sink, s);
  };
  return k;
}

}  // namespace explica::pipelines
