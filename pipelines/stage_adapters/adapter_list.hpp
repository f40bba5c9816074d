#pragma once
// The stage adapters compiled into the runner, in the order `explica stages` lists them.
#include <vector>

#include "pipelines/stage_catalog.hpp"

namespace explica::pipelines {

using StageKindFactory = StageKind (*)();
std::vector<StageKindFactory> adapter_factories();

}  // namespace explica::pipelines
