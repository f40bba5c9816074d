#pragma once
// Small labeled rover corpora for stage tests: generated problems, FF plans for G', the rover
// ground-truth labels.
#include <vector>

#include "formats/records.hpp"
#include "stages/rover/rover_generator.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_solver.hpp"
#include "stages/solve.hpp"

namespace explica::test {

inline std::vector<formats::LabeledPlan> rover_corpus(int count, std::uint64_t seed, int max_hidden = 3) {
  stages::rover::RoverGeneratorParameters parameters;
  parameters.max_hidden = max_hidden;
  stages::rover::RoverProblemGenerator generator(parameters, seed);
  stages::rover::RoverDistanceCache cache;
  stages::SolveParameters solve;
  solve.threads = 1;
  std::vector<formats::LabeledPlan> corpus;
  for (int i = 0; i < count; ++i) {
    formats::LabeledPlan lp;
    lp.plan = stages::solve_problem(generator.problem(static_cast<std::uint64_t>(i)), solve);
    lp.labels = stages::rover::label_rover_plan(generator.layout(static_cast<std::uint64_t>(i)), lp.plan.actions, cache);
    lp.labeler = "rover-oracle";
    corpus.push_back(std::move(lp));
  }
  return corpus;
}

}  // namespace explica::test
