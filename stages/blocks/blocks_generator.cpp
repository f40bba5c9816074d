#include "stages/blocks/blocks_generator.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>

#include "stages/blocks/blocks_solver.hpp"
#include "stages/portable_random.hpp"

namespace explica::stages::blocks {

void BlocksGeneratorParameters::check() const {
  if (min_height < 1 || max_height < min_height) throw std::invalid_argument("blocks generator: empty height range");
  if (min_extra_blocks < 0 || max_extra_blocks < min_extra_blocks)
    throw std::invalid_argument("blocks generator: empty extra-blocks range");
  if (max_height + max_extra_blocks > kMaxBlocks)
    throw std::invalid_argument("blocks generator: at most " + std::to_string(kMaxBlocks) + " blocks");
  if (min_heavy < 0 || max_heavy < min_heavy) throw std::invalid_argument("blocks generator: empty heavy range");
  if (heavy_lift_cost < 1) throw std::invalid_argument("blocks generator: heavy_lift_cost must be >= 1");
}

std::string BlocksGeneratorParameters::to_json() const {
  nlohmann::ordered_json j;
  j["height"] = {min_height, max_height};
  j["extra_blocks"] = {min_extra_blocks, max_extra_blocks};
  j["heavy"] = {min_heavy, max_heavy};
  j["heavy_lift_cost"] = heavy_lift_cost;
  return j.dump();
}

BlocksProblemGenerator::BlocksProblemGenerator(BlocksGeneratorParameters parameters, std::uint64_t seed)
    : parameters_(parameters), seed_(seed) {
  parameters_.check();
}

BlocksLayout BlocksProblemGenerator::layout(std::uint64_t index) const {
  const auto& p = parameters_;
  std::mt19937_64 rng(derived_seed(seed_, index));
  BlocksLayout layout;
  layout.tower_height = uniform_between(rng, p.min_height, p.max_height);
  const int n = layout.tower_height + uniform_between(rng, p.min_extra_blocks, p.max_extra_blocks);
  for (int b = 0; b < n; ++b) layout.names.push_back("b" + std::to_string(b + 1));
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int b = 0; b < n; ++b) order[static_cast<std::size_t>(b)] = b;
  portable_shuffle(order, rng);
  for (int b : order) {
    std::vector<std::size_t> open;  // stacks a block may still go on
    for (std::size_t s = 0; s < layout.stacks.size(); ++s)
      if (static_cast<int>(layout.stacks[s].size()) < layout.tower_height - 1) open.push_back(s);
    const int choice = uniform_between(rng, 0, static_cast<int>(open.size()));  // open.size() = a new stack
    if (choice == static_cast<int>(open.size())) layout.stacks.push_back({b});
    else layout.stacks[open[static_cast<std::size_t>(choice)]].push_back(b);
  }
  const int heavy = uniform_between(rng, std::min(p.min_heavy, n), std::min(p.max_heavy, n));
  std::vector<int> blocks(order);
  portable_shuffle(blocks, rng);
  layout.heavy.assign(blocks.begin(), blocks.begin() + heavy);
  std::sort(layout.heavy.begin(), layout.heavy.end());
  layout.heavy_lift_cost = p.heavy_lift_cost;
  layout.light_lift_cost = 1;
  layout.check();
  return layout;
}

formats::Problem blocks_problem(const BlocksLayout& layout, const std::string& problem_id, std::uint64_t seed) {
  formats::Problem problem;
  problem.problem_id = problem_id;
  problem.group_id = problem_id;
  problem.domain_name = std::string(kDomainName);
  problem.domain_pddl = std::string(domain_pddl());
  problem.problem_pddl = problem_pddl(layout, problem_id);
  problem.public_goal = goal_atoms();
  problem.seed = seed;
  problem.attributes.push_back({std::string(kLayoutAttribute), layout_to_json(layout)});
  return problem;
}

formats::Problem BlocksProblemGenerator::problem(std::uint64_t index) const {
  std::string number = std::to_string(index);
  if (number.size() < 6) number.insert(0, 6 - number.size(), '0');
  formats::Problem problem = blocks_problem(layout(index), "blocks-" + std::to_string(seed_) + "-" + number, seed_);
  problem.attributes.push_back({"blocks.generator", parameters_.to_json()});
  problem.attributes.push_back({"index", std::to_string(index)});
  return problem;
}

BlocksPlanComparison compare_plans(const BlocksLayout& layout) {
  BlocksPlanComparison comparison;
  const auto optimal = cost_optimal_plan(layout);
  if (!optimal) throw std::invalid_argument("blocks problem has no solution");
  comparison.optimal_cost = optimal->cost;
  comparison.optimal_cost_plan_length = optimal->actions.size();
  BlocksDistanceCache cache;
  comparison.uniform_optimal_length = static_cast<std::size_t>(cache.distances_for(layout)(initial_state(layout)));
  return comparison;
}

}  // namespace explica::stages::blocks
