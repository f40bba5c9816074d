#pragma once
// The simulated human of the blocks study (paper Sec. V.B, DESIGN §2).  The human knows the goal
// (a tower of the given height) but cannot tell heavy blocks from light ones, so judges with
// uniform costs: a_i is BUILD-TOWER when it shortens the uniform-cost optimal plan
// (h*(s_i) < h*(s_{i-1}), UniformCostDistances), else ∅.  The study measured explicability
// only, with one task label, so every next label is ∅ and a_0 is ({START}, ∅).
#include <string>
#include <vector>

#include "formats/records.hpp"
#include "stages/blocks/blocks_solver.hpp"

namespace explica::stages::blocks {

// labels[0] is a_0; size = actions + 1.  Throws BlocksPlanError for an inapplicable action.
std::vector<formats::StepLabel> label_blocks_plan(const BlocksLayout& layout, const std::vector<std::string>& actions,
                                                  BlocksDistanceCache& cache);

}  // namespace explica::stages::blocks
