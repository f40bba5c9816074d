#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::pipelines {

const Endpoint& StageRun::input(const std::string& role) const {
  const auto it = inputs.find(role);
  if (it == inputs.end()) throw cli::InputError("stage needs an input '" + role + "'");
  return it->second;
}

void check_stage_parameters(const StageKind& kind, const formats::Json& parameters) {
  check_parameters(kind.name, kind.parameters, parameters);
  if (kind.check_combination) kind.check_combination(parameters);
}

}  // namespace explica::pipelines
