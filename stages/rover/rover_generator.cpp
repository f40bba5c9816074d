#include "stages/rover/rover_generator.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "stages/portable_random.hpp"

namespace explica::stages::rover {
namespace {

std::string padded(std::uint64_t n, int width) {
  std::string text = std::to_string(n);
  if (static_cast<int>(text.size()) < width) text.insert(0, static_cast<std::size_t>(width) - text.size(), '0');
  return text;
}

}  // namespace

void RoverGeneratorParameters::check() const {
  auto range = [](int low, int high, int floor, const char* what) {
    if (low < floor || high < low)
      throw std::invalid_argument(std::string("rover generator: ") + what + " range " + std::to_string(low) + ".." +
                                  std::to_string(high) + " is empty or below " + std::to_string(floor));
  };
  if (width < 1 || height < 1) throw std::invalid_argument("rover generator: grid must be at least 1x1");
  range(min_resources, max_resources, 1, "resource");
  range(min_storage, max_storage, 1, "storage");
  range(min_observations, max_observations, 0, "observation");
  range(min_hidden, max_hidden, 0, "hidden-goal");
  if (variants_per_layout < 1) throw std::invalid_argument("rover generator: variants_per_layout must be >= 1");
  if (std::max(max_resources, max_storage) > 8 || max_storage > 8 || max_observations > 8)
    throw std::invalid_argument("rover generator: at most 8 resources, storage areas and observation sites each");
  const int largest = 1 + std::max(max_resources, max_storage) + max_storage + max_observations + max_hidden;
  if (largest > width * height)
    throw std::invalid_argument("rover generator: a " + std::to_string(width) + "x" + std::to_string(height) +
                                " grid has too few cells for " + std::to_string(largest) + " distinct positions");
}

std::string RoverGeneratorParameters::to_json() const {
  nlohmann::ordered_json j;
  j["width"] = width;
  j["height"] = height;
  j["resources"] = {min_resources, max_resources};
  j["storage"] = {min_storage, max_storage};
  j["observations"] = {min_observations, max_observations};
  j["hidden"] = {min_hidden, max_hidden};
  j["variants_per_layout"] = variants_per_layout;
  return j.dump();
}

RoverProblemGenerator::RoverProblemGenerator(RoverGeneratorParameters parameters, std::uint64_t seed)
    : parameters_(parameters), seed_(seed) {
  parameters_.check();
}

RoverLayout RoverProblemGenerator::layout(std::uint64_t index) const {
  const auto& p = parameters_;
  const std::uint64_t group = index / static_cast<std::uint64_t>(p.variants_per_layout);
  const std::uint64_t variant = index % static_cast<std::uint64_t>(p.variants_per_layout);
  std::mt19937_64 rng(derived_seed(seed_, group));
  int resources = uniform_between(rng, p.min_resources, p.max_resources);
  const int storage = uniform_between(rng, p.min_storage, p.max_storage);
  const int observations = uniform_between(rng, p.min_observations, p.max_observations);
  resources = std::max(resources, storage);
  std::vector<int> cells(static_cast<std::size_t>(p.width * p.height));
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = static_cast<int>(c);
  portable_shuffle(cells, rng);

  RoverLayout layout;
  layout.width = p.width;
  layout.height = p.height;
  auto next = cells.begin();
  layout.rover = *next++;
  layout.resources.assign(next, next + resources);
  next += resources;
  layout.storage.assign(next, next + storage);
  next += storage;
  layout.observations.assign(next, next + observations);
  next += observations;
  std::vector<int> free_cells(next, cells.end());

  // Each variant draws after the public part, in order, so variant v is the same whatever the count.
  for (std::uint64_t v = 0; v <= variant; ++v) {
    const int hidden = uniform_between(rng, p.min_hidden, p.max_hidden);
    std::vector<int> shuffled = free_cells;
    portable_shuffle(shuffled, rng);
    layout.hidden.assign(shuffled.begin(), shuffled.begin() + hidden);
  }
  layout.check();
  return layout;
}

formats::Problem RoverProblemGenerator::problem(std::uint64_t index) const {
  const RoverLayout layout = this->layout(index);
  const std::uint64_t group = index / static_cast<std::uint64_t>(parameters_.variants_per_layout);
  formats::Problem problem;
  problem.problem_id = "rover-" + std::to_string(seed_) + "-" + padded(index, 6);
  problem.group_id = parameters_.variants_per_layout > 1 ? "rover-" + std::to_string(seed_) + "-g" + padded(group, 6)
                                                         : problem.problem_id;
  problem.domain_name = std::string(kDomainName);
  problem.domain_pddl = std::string(domain_pddl());
  problem.problem_pddl = problem_pddl(layout, problem.problem_id);
  problem.public_goal = public_goal_atoms(layout);
  problem.hidden_goal = hidden_goal_atoms(layout);
  problem.seed = seed_;
  problem.attributes.push_back({std::string(kLayoutAttribute), layout_to_json(layout)});
  problem.attributes.push_back({"rover.generator", parameters_.to_json()});
  problem.attributes.push_back({"index", std::to_string(index)});
  if (parameters_.variants_per_layout > 1) problem.attributes.push_back({"candidate_set", problem.group_id});
  return problem;
}

}  // namespace explica::stages::rover
