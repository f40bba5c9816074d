#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::pipelines {

const Endpoint& StageRun::input(const std::string& role) const {
  const auto it = inputs.find(role);
  if (it == inputs.end()) throw cli::InputError("stage needs an input '" + role + "'");
  return it->second;
}

std::optional<std::string> stage_kind_defect(const StageKind& kind) {
  using Kind = StageSharding::Kind;
  if (kind.sharding.kind == Kind::Undeclared)
    return "stage kind " + kind.name + " declares no sharding (StageKind::sharding: whole, input_records or generated_count)";
  if (kind.sharding.kind == Kind::InputRecords) {
    bool found = false;
    for (const auto& in : kind.inputs) found = found || in.role == kind.sharding.role;
    if (!found) return "stage kind " + kind.name + " shards input '" + kind.sharding.role + "', which it does not have";
  }
  return std::nullopt;
}

void check_stage_parameters(const StageKind& kind, const formats::Json& parameters) {
  check_parameters(kind.name, kind.parameters, parameters);
  if (kind.check_combination) kind.check_combination(parameters);
}

}  // namespace explica::pipelines
