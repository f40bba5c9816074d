#pragma once
// One solved blocks plan (the generator's first problem, its cost-optimal plan), for the label
// tests that need a blocks plan beside the rover corpus.
#include "formats/records.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_solver.hpp"
#include "stages/blocks/blocks_world.hpp"

namespace explica::test {

inline formats::Plan solved_blocks_plan() {
  const stages::blocks::BlocksProblemGenerator generator({}, 8);
  formats::Plan plan;
  plan.problem = generator.problem(0);
  plan.plan_id = "b0";
  plan.status = "solved";
  plan.actions = stages::blocks::cost_optimal_plan(stages::blocks::layout_of(plan.problem))->actions;
  return plan;
}

}  // namespace explica::test
