#pragma once
// Random heavy-blocks problems.  Problem k depends only on (parameters, seed, k) (its own
// std::mt19937_64 seeded with derived_seed(seed, k), portable draws).  Draw order: tower height
// k in its range; the number of blocks k + extra; a shuffle of the blocks, each then put on the
// table or on an existing stack chosen uniformly among those still lower than k - 1 (so no
// initial stack already is the tower); the number of heavy blocks; a shuffle choosing them.
#include <cstdint>
#include <string>

#include "formats/records.hpp"
#include "stages/blocks/blocks_world.hpp"

namespace explica::stages::blocks {

struct BlocksGeneratorParameters {
  int min_height = 3, max_height = 3;
  int min_extra_blocks = 0, max_extra_blocks = 2;  // blocks beyond the tower height
  int min_heavy = 1, max_heavy = 2;                // clamped to the number of blocks
  int heavy_lift_cost = 4;                         // the weight; light blocks cost 1 to lift
  void check() const;
  std::string to_json() const;
};

class BlocksProblemGenerator {
 public:
  BlocksProblemGenerator(BlocksGeneratorParameters parameters, std::uint64_t seed);
  BlocksLayout layout(std::uint64_t index) const;
  formats::Problem problem(std::uint64_t index) const;

 private:
  BlocksGeneratorParameters parameters_;
  std::uint64_t seed_;
};

// A Problem record for a layout (what the generator and the committed sets both use).
formats::Problem blocks_problem(const BlocksLayout& layout, const std::string& problem_id, std::uint64_t seed);

// Whether every cost-optimal plan is longer than the uniform-cost optimum, i.e. the robot's
// OPT plan must contain actions the simulated human finds inexplicable.
struct BlocksPlanComparison {
  std::int64_t optimal_cost = 0;
  std::size_t optimal_cost_plan_length = 0;  // the shortest of the cost-optimal plans
  std::size_t uniform_optimal_length = 0;
  bool cost_optimal_is_less_explicable() const { return optimal_cost_plan_length > uniform_optimal_length; }
};
BlocksPlanComparison compare_plans(const BlocksLayout& layout);

}  // namespace explica::stages::blocks
