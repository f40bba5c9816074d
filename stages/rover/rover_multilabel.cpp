// The multi-label rover labeler (rover_multilabel.hpp).
#include "stages/rover/rover_multilabel.hpp"

#include <algorithm>
#include <climits>
#include <set>
#include <stdexcept>

#include "stages/measures/label_measures.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_simulator.hpp"
#include "stages/rover/rover_targets.hpp"

namespace explica::stages::rover {
namespace {

std::vector<Target> closest(const RoverLayout& layout, const std::vector<Target>& targets, int cell) {
  int best = INT_MAX;
  for (const auto& t : targets) best = std::min(best, layout.distance(cell, t.cell));
  std::vector<Target> result;
  for (const auto& t : targets)
    if (layout.distance(cell, t.cell) == best) result.push_back(t);
  return result;
}

std::set<std::string> tasks_of(const std::vector<Target>& targets) {
  std::set<std::string> tasks;
  for (const auto& t : targets) tasks.insert(std::string(task_name(t.task)));
  return tasks;
}


std::vector<std::string> as_label(const std::set<std::string>& tasks) { return {tasks.begin(), tasks.end()}; }

constexpr std::size_t kCachedLayouts = 8;  // as the label stage's other labelers

class MultiLabelRoverLabeler final : public PlanLabeler {
 public:
  const std::string& name() const override { return name_; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    try {
      if (cache_.layouts_cached() >= kCachedLayouts) cache_ = RoverDistanceCache();
      return label_rover_plan_with_sets(layout_of(plan.problem), plan.actions, cache_);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("plan '" + plan.plan_id + "': " + e.what());
    }
  }

 private:
  std::string name_{kMultiLabelLabeler};
  RoverDistanceCache cache_;
};

}  // namespace

std::vector<formats::StepLabel> label_rover_plan_with_sets(const RoverLayout& layout,
                                                           const std::vector<std::string>& actions,
                                                           RoverDistanceCache& cache) {
  const auto states = simulate(layout, actions);
  const auto& distance = cache.distances_for(layout);
  std::vector<formats::StepLabel> labels(actions.size() + 1);
  labels[0].current = {std::string(measures::kStartLabel)};
  labels[0].next = as_label(tasks_of(closest(layout, targets_of(layout, states[0]), states[0].position)));

  for (std::size_t i = 1; i <= actions.size(); ++i) {
    const RoverState& before = states[i - 1];
    const RoverState& after = states[i];
    const int p_before = distance(before), p_after = distance(after);
    if (!makes_progress(p_before, p_after)) continue;  // (∅, ∅)
    const RoverAction action = parse_action(layout, actions[i - 1]);
    std::vector<Target> served = targets_served_in_place(layout, action);
    if (action.kind == RoverActionKind::navigate) {
      std::vector<Target> approached;
      for (const auto& t : targets_of(layout, before))
        if (layout.distance(action.to, t.cell) < layout.distance(action.from, t.cell)) approached.push_back(t);
      served = closest(layout, approached, action.to);
    }
    if (served.empty()) continue;  // a move that approaches no target: (∅, ∅)
    labels[i].current = as_label(tasks_of(served));
    std::set<std::string> next;
    for (const auto& target : served) {
      const RoverState done = with_task_done(before, target);
      const auto left = tasks_of(closest(layout, targets_of(layout, done), target.cell));
      next.insert(left.begin(), left.end());
    }
    labels[i].next = as_label(next);
  }
  return labels;
}

std::unique_ptr<PlanLabeler> make_multilabel_rover_labeler() { return std::make_unique<MultiLabelRoverLabeler>(); }

}  // namespace explica::stages::rover
