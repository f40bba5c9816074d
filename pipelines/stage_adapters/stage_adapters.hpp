#pragma once
// Adapters from the runner to the pure stage functions of stages/: one function per stage
// kind, each in stage_adapters/<kind>_adapter.cpp.
#include <vector>

#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::pipelines {

std::vector<StageKind> builtin_stage_kinds();

}  // namespace explica::pipelines
