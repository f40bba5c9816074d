#pragma once
// The paper's blocks sets (Sec. V.B), re-made by a fixed recipe, committed under
// datasets/blocks/ with a manifest (a test checks that the files equal the recipe's output):
//  - train: 23 problems of tower height 3; in exactly 4 of them the cost-optimal plan is not
//    the most explicable one (every cost-optimal plan is longer than the uniform-cost optimum,
//    so the simulated human sees inexplicable actions in it).
//  - test: 8 problems of heights 3-5 (2 of height 3, 3 of 4, 3 of 5), all of that kind: the
//    paper generated test problems "only for cases where plans are more likely to be
//    inexplicable".
// Recipe: BlocksProblemGenerator with the parameters below, indices scanned from 0, the first
// problems of each kind taken.  The paper's problems were made by hand; these are ours.
#include <cstdint>
#include <string>
#include <vector>

#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_solver.hpp"

namespace explica::stages::blocks {

inline constexpr std::uint64_t kPaperSetSeed = 2017;
inline constexpr int kTrainingProblems = 23;
inline constexpr int kTrainingInexplicable = 4;

struct PaperSetProblem {
  std::string split;       // "train" or "test"
  std::string problem_id;  // "train-01", "test-08"
  BlocksLayout layout;
  BlocksGeneratorParameters generator;
  std::uint64_t generator_seed = 0;
  std::uint64_t generator_index = 0;
  BlocksPlanComparison comparison;
  BlocksPlan cost_optimal;  // the robot's OPT plan
};

// Deterministic: the same list every time.
std::vector<PaperSetProblem> paper_blocks_sets();

}  // namespace explica::stages::blocks
