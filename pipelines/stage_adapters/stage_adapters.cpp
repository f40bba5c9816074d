#include "pipelines/stage_adapters/stage_adapters.hpp"

#include <map>
#include <stdexcept>
#include <string>

#include "pipelines/stage_adapters/adapter_list.hpp"

namespace explica::pipelines {
namespace {

// The catalog declared in catalog/stage_catalog.hpp lives here, in the one room that knows every
// stage kind, so catalog/ below needs nothing from the adapters above it.
std::map<std::string, StageKind>& catalog() {
  static std::map<std::string, StageKind>* kinds = [] {
    auto* created = new std::map<std::string, StageKind>;
    for (auto& kind : builtin_stage_kinds()) {
      if (const auto defect = stage_kind_defect(kind)) throw std::logic_error(*defect);
      created->emplace(kind.name, std::move(kind));
    }
    return created;
  }();
  return *kinds;
}

}  // namespace

std::vector<StageKind> builtin_stage_kinds() {
  std::vector<StageKind> kinds;
  for (auto make : adapter_factories()) kinds.push_back(make());
  return kinds;
}

void add_stage_kind(StageKind kind) {
  if (const auto defect = stage_kind_defect(kind)) throw std::logic_error(*defect);
  auto name = kind.name;
  catalog()[name] = std::move(kind);
}

const StageKind* find_stage_kind(const std::string& name) {
  const auto it = catalog().find(name);
  return it == catalog().end() ? nullptr : &it->second;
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
