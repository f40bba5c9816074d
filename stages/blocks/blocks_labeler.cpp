#include "stages/blocks/blocks_labeler.hpp"

#include "stages/measures/label_measures.hpp"

namespace explica::stages::blocks {

std::vector<formats::StepLabel> label_blocks_plan(const BlocksLayout& layout, const std::vector<std::string>& actions,
                                                  BlocksDistanceCache& cache) {
  const auto states = simulate(layout, actions);
  const auto& distance = cache.distances_for(layout);
  std::vector<formats::StepLabel> labels(actions.size() + 1);
  labels[0].current = {std::string(measures::kStartLabel)};
  int previous = distance(states[0]);
  for (std::size_t i = 1; i < states.size(); ++i) {
    const int now = distance(states[i]);
    if (now < previous) labels[i].current = {std::string(kBuildTower)};
    previous = now;
  }
  return labels;
}

}  // namespace explica::stages::blocks
