#include "pipelines/catalog/stage_catalog.hpp"

#include "pipelines/stage_adapters/stage_adapters.hpp"

namespace explica::pipelines {
namespace {

std::map<std::string, StageKind>& catalog() {
  static std::map<std::string, StageKind>* kinds = [] {
    auto* created = new std::map<std::string, StageKind>;
    for (auto& kind : builtin_stage_kinds()) created->emplace(kind.name, std::move(kind));
    return created;
  }();
  return *kinds;
}

}  // namespace

const Endpoint& StageRun::input(const std::string& role) const {
  const auto it = inputs.find(role);
  if (it == inputs.end()) throw cli::InputError("stage needs an input '" + role + "'");
  return it->second;
}

void add_stage_kind(StageKind kind) {
  auto name = kind.name;
  catalog()[name] = std::move(kind);
}

const StageKind* find_stage_kind(const std::string& name) {
  const auto it = catalog().find(name);
  return it == catalog().end() ? nullptr : &it->second;
}

void check_stage_parameters(const StageKind& kind, const formats::Json& parameters) {
  check_parameters(kind.name, kind.parameters, parameters);
  if (kind.check_combination) kind.check_combination(parameters);
}

const ParameterSpec& stage_parameter(const std::string& kind, const std::string& name) {
  const StageKind* k = find_stage_kind(kind);
  const ParameterSpec* spec = k ? find_parameter(k->parameters, name) : nullptr;
  if (!spec) throw std::logic_error("stage " + kind + " declares no parameter " + name);
  return *spec;
}

std::vector<const StageKind*> stage_kinds() {
  std::vector<const StageKind*> out;
  for (const auto& [name, kind] : catalog()) out.push_back(&kind);
  return out;
}

}  // namespace explica::pipelines
