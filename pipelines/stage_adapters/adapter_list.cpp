#include "pipelines/stage_adapters/adapter_list.hpp"

namespace explica::pipelines {

std::vector<StageKindFactory> adapter_factories() { return {}; }

}  // namespace explica::pipelines
