#include "stages/blocks/blocks_paper_sets.hpp"

#include <algorithm>
#include <stdexcept>

namespace explica::stages::blocks {
namespace {

std::string numbered(const std::string& split, int n) {
  return split + "-" + (n < 10 ? "0" : "") + std::to_string(n);
}

// Scans generator indices from 0; `want(comparison)` returns true to take a problem.
template <class Want>
void scan(const BlocksGeneratorParameters& parameters, std::uint64_t seed, const std::string& split, int count,
          Want&& want, std::vector<PaperSetProblem>& out) {
  BlocksProblemGenerator generator(parameters, seed);
  int taken = 0;
  for (std::uint64_t index = 0; taken < count; ++index) {
    if (index > 100000) throw std::logic_error("paper blocks sets: recipe found too few problems");
    PaperSetProblem p;
    p.layout = generator.layout(index);
    p.comparison = compare_plans(p.layout);
    if (!want(p.comparison)) continue;
    p.split = split;
    p.generator = parameters;
    p.generator_seed = seed;
    p.generator_index = index;
    p.cost_optimal = *cost_optimal_plan(p.layout);
    out.push_back(std::move(p));
    ++taken;
  }
}

}  // namespace

std::vector<PaperSetProblem> paper_blocks_sets() {
  std::vector<PaperSetProblem> train, test;
  BlocksGeneratorParameters height_three;
  height_three.min_height = height_three.max_height = 3;
  height_three.min_extra_blocks = 0;
  height_three.max_extra_blocks = 2;
  // Training: the first 4 inexplicable and the first 19 other problems, kept in index order.
  std::vector<PaperSetProblem> inexplicable, ordinary;
  scan(height_three, kPaperSetSeed, "train", kTrainingInexplicable,
       [](const BlocksPlanComparison& c) { return c.cost_optimal_is_less_explicable(); }, inexplicable);
  scan(height_three, kPaperSetSeed, "train", kTrainingProblems - kTrainingInexplicable,
       [](const BlocksPlanComparison& c) { return !c.cost_optimal_is_less_explicable(); }, ordinary);
  train = std::move(inexplicable);
  train.insert(train.end(), ordinary.begin(), ordinary.end());
  std::sort(train.begin(), train.end(),
            [](const PaperSetProblem& a, const PaperSetProblem& b) { return a.generator_index < b.generator_index; });
  for (std::size_t k = 0; k < train.size(); ++k) train[k].problem_id = numbered("train", static_cast<int>(k) + 1);

  const std::pair<int, int> heights[] = {{3, 2}, {4, 3}, {5, 3}};
  for (const auto& [height, count] : heights) {
    BlocksGeneratorParameters parameters;
    parameters.min_height = parameters.max_height = height;
    parameters.min_extra_blocks = 0;
    parameters.max_extra_blocks = 1;
    // A seed apart from training's, so test problems are new scenarios.
    scan(parameters, kPaperSetSeed + 100 + static_cast<std::uint64_t>(height), "test", count,
         [](const BlocksPlanComparison& c) { return c.cost_optimal_is_less_explicable(); }, test);
  }
  for (std::size_t k = 0; k < test.size(); ++k) test[k].problem_id = numbered("test", static_cast<int>(k) + 1);
  train.insert(train.end(), test.begin(), test.end());
  return train;
}

}  // namespace explica::stages::blocks
