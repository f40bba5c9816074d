#include "stages/rover/rover_labeler.hpp"

#include <algorithm>
#include <climits>
#include <optional>

#include "stages/measures/label_measures.hpp"

namespace explica::stages::rover {
namespace {

enum class Task { collect, store, observe };

struct Target {
  int cell;
  Task task;
  int index;  // into the layout list of its kind
};

std::string_view task_name(Task task) {
  switch (task) {
    case Task::collect: return kCollect;
    case Task::store: return kStore;
    case Task::observe: return kObserve;
  }
  return {};
}

std::vector<Target> targets_of(const RoverLayout& layout, const RoverState& state) {
  std::vector<Target> targets;
  const std::uint32_t all_storage = layout.storage.size() >= 32 ? ~0u : (1u << layout.storage.size()) - 1u;
  if (!state.loaded && state.stored != all_storage) {
    for (std::size_t k = 0; k < layout.resources.size(); ++k)
      if (state.resources_left >> k & 1u) targets.push_back({layout.resources[k], Task::collect, static_cast<int>(k)});
  }
  if (state.loaded) {
    for (std::size_t k = 0; k < layout.storage.size(); ++k)
      if (!(state.stored >> k & 1u)) targets.push_back({layout.storage[k], Task::store, static_cast<int>(k)});
  }
  for (std::size_t k = 0; k < layout.observations.size(); ++k)
    if (!(state.observed >> k & 1u)) targets.push_back({layout.observations[k], Task::observe, static_cast<int>(k)});
  return targets;
}

// The closest targets to `cell` (all of them when several are equally close).
std::vector<Target> closest(const RoverLayout& layout, const std::vector<Target>& targets, int cell) {
  int best = INT_MAX;
  for (const auto& t : targets) best = std::min(best, layout.distance(cell, t.cell));
  std::vector<Target> result;
  for (const auto& t : targets)
    if (layout.distance(cell, t.cell) == best) result.push_back(t);
  return result;
}

// The one task of `targets`, or nullopt when they are empty or disagree.
std::optional<Task> single_task(const std::vector<Target>& targets) {
  if (targets.empty()) return std::nullopt;
  for (const auto& t : targets)
    if (t.task != targets.front().task) return std::nullopt;
  return targets.front().task;
}

RoverState with_task_done(RoverState state, const Target& target) {
  state.position = target.cell;
  switch (target.task) {
    case Task::collect:
      state.loaded = true;
      state.resources_left &= ~(1u << target.index);
      break;
    case Task::store:
      state.loaded = false;
      state.stored |= 1u << target.index;
      break;
    case Task::observe: state.observed |= 1u << target.index; break;
  }
  return state;
}

// The next task once `target` is done, from the state before it was done.
std::optional<Task> next_task(const RoverLayout& layout, const RoverState& before, const Target& target) {
  const RoverState after = with_task_done(before, target);
  const auto remaining = targets_of(layout, after);
  if (remaining.empty()) return std::nullopt;  // the current task was the last one
  return single_task(closest(layout, remaining, target.cell));
}

std::vector<std::string> label_of(std::optional<Task> task) {
  if (!task) return {};
  return {std::string(task_name(*task))};
}

int target_index(const std::vector<int>& cells, int cell) {
  return static_cast<int>(std::find(cells.begin(), cells.end(), cell) - cells.begin());
}

}  // namespace

std::vector<formats::StepLabel> label_rover_plan(const RoverLayout& layout, const std::vector<std::string>& actions,
                                                 RoverDistanceCache& cache) {
  const auto states = simulate(layout, actions);
  const auto& distance = cache.distances_for(layout);
  std::vector<formats::StepLabel> labels(actions.size() + 1);

  labels[0].current = {std::string(measures::kStartLabel)};
  labels[0].next = label_of(single_task(closest(layout, targets_of(layout, states[0]), states[0].position)));

  for (std::size_t i = 1; i <= actions.size(); ++i) {
    const RoverState& before = states[i - 1];
    const RoverState& after = states[i];
    const int p_before = distance(before), p_after = distance(after);
    const bool progress = p_after != PublicGoalDistances::kUnreachable &&
                          (p_before == PublicGoalDistances::kUnreachable || p_after < p_before);
    if (!progress) continue;  // (∅, ∅)

    const RoverAction action = parse_action(layout, actions[i - 1]);
    std::vector<Target> served;  // the target cells the current task is about
    switch (action.kind) {
      case RoverActionKind::load:
        served = {{action.from, Task::collect, target_index(layout.resources, action.from)}};
        break;
      case RoverActionKind::unload:
        served = {{action.from, Task::store, target_index(layout.storage, action.from)}};
        break;
      case RoverActionKind::observe:
        served = {{action.from, Task::observe, target_index(layout.observations, action.from)}};
        break;
      case RoverActionKind::navigate: {
        std::vector<Target> approached;
        for (const auto& t : targets_of(layout, before))
          if (layout.distance(action.to, t.cell) < layout.distance(action.from, t.cell)) approached.push_back(t);
        served = closest(layout, approached, action.to);
        if (!single_task(served)) continue;  // no target approached, or a tie between tasks: (∅, ∅)
        break;
      }
    }
    labels[i].current = label_of(served.front().task);
    // The state the task starts from: for load/unload/observe the task is done by a_i itself.
    labels[i].next = label_of(next_task(layout, before, served.front()));
    for (std::size_t k = 1; k < served.size(); ++k)
      if (label_of(next_task(layout, before, served[k])) != labels[i].next) labels[i].next.clear();
  }
  return labels;
}

}  // namespace explica::stages::rover
