#include <fmt/core.h>

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/permute.hpp"

namespace explica::pipelines {

StageKind permute_stage_kind() {
  StageKind k;
  k.name = "permute";
  // 2: the domain's constants are no longer renamed (version 1 exchanged them with objects of
  // their type, which changed what a copy means).  3: labels naming tasks made from objects (a
  // tasks file's NAME-$k) are renamed with those objects (rover and blocks copies are unchanged).
  // 4: within roles (planner/object_roles.hpp): an untyped domain's objects are renamed within
  // the roles inferred from argument positions, no longer every object into every other.
  k.version = 4;
  k.summary = "k object-name permutations per labeled plan (within types, or inferred roles in an untyped domain; "
              "labels unchanged; group kept)";
  k.inputs = {{"plans", "LabeledPlan"}};
  k.output_type = "LabeledPlan";
  k.sharding = StageSharding::input_records("plans");  // seeds from (seed, plan_id)
  k.parameters = {
      integer_parameter("per_plan", 0, 10'000, "10", "k: permutations per plan"),
      seed_parameter(),
      boolean_parameter("keep_original", "true", "also pass the plan itself"),
      choice_parameter("roles", {"auto", "types", "inferred"}, "auto",
                       "what an object may be renamed into: auto = its PDDL type in a typed domain, its role inferred "
                       "from argument positions in an untyped one; types = PDDL types only (untyped: any object); "
                       "inferred = roles in typed domains too"),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::PermuteParameters s;
    s.per_plan = p.get<std::uint32_t>("per_plan");
    s.seed = p.get<std::uint64_t>("seed");
    s.keep_original = p.get<bool>("keep_original");
    const std::string roles = p.get<std::string>("roles");
    s.roles = roles == "types"      ? stages::PermuteRoles::types
              : roles == "inferred" ? stages::PermuteRoles::inferred
                                    : stages::PermuteRoles::automatic;
    p.finish();
    const Endpoint& in = run.input("plans");
    auto source = open_source<formats::LabeledPlan>(in);
    const auto n = expected_records(in);
    auto sink = progress_sink<formats::LabeledPlan>(
        run, "permute", n ? std::optional<std::uint64_t>(*n * (s.per_plan + (s.keep_original ? 1 : 0))) : std::nullopt);
    const auto summary = stages::permute(*source, *sink, s);
    if (!summary.roles.empty()) fmt::print(stderr, "[permute] objects {}\n", summary.roles);
  };
  return k;
}

}  // namespace explica::pipelines
