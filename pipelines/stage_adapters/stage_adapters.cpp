#include "pipelines/stage_adapters/stage_adapters.hpp"

#include "pipelines/stage_adapters/adapter_list.hpp"

namespace explica::pipelines {

std::vector<StageKind> builtin_stage_kinds() {
  std::vector<StageKind> kinds;
  for (auto make : adapter_factories()) kinds.push_back(make());
  return kinds;
}

}  // namespace explica::pipelines
