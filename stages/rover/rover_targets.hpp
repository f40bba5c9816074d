#pragma once
// What is left to do in a rover state, as the labelers see it: each remaining resource to collect
// (while the rover is empty and some storage is free), each free storage to fill (while loaded),
// each site not yet observed; the state after one of those tasks is done; whether an action
// makes progress, and the target an action in place (load, unload, observe) serves.  One definition
// for the exact labeler (rover_labeler.cpp) and the multi-label one (rover_multilabel.cpp), so
// the two cannot drift apart on what a target is.
#include <algorithm>
#include <cstdint>
#include <string_view>
#include <vector>

#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_simulator.hpp"
#include "stages/rover/rover_solver.hpp"

namespace explica::stages::rover {

enum class Task { collect, store, observe };

struct Target {
  int cell;
  Task task;
  int index;  // into the layout list of its kind
};

inline std::string_view task_name(Task task) {
  switch (task) {
    case Task::collect: return kCollect;
    case Task::store: return kStore;
    case Task::observe: return kObserve;
  }
  return {};
}

inline std::vector<Target> targets_of(const RoverLayout& layout, const RoverState& state) {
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

inline RoverState with_task_done(RoverState state, const Target& target) {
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

inline int target_index(const std::vector<int>& cells, int cell) {
  return static_cast<int>(std::find(cells.begin(), cells.end(), cell) - cells.begin());
}

// An action is labeled only when it brings the public goal closer (distances from
// PublicGoalDistances; unreachable before and reachable after counts as closer).
inline bool makes_progress(int distance_before, int distance_after) {
  return distance_after != PublicGoalDistances::kUnreachable &&
         (distance_before == PublicGoalDistances::kUnreachable || distance_after < distance_before);
}

// The one target a load, unload or observe serves: the resource, storage or site at its cell.
// Empty for a move (which target a move serves is each labeler's own judgement).
inline std::vector<Target> targets_served_in_place(const RoverLayout& layout, const RoverAction& action) {
  switch (action.kind) {
    case RoverActionKind::load: return {{action.from, Task::collect, target_index(layout.resources, action.from)}};
    case RoverActionKind::unload: return {{action.from, Task::store, target_index(layout.storage, action.from)}};
    case RoverActionKind::observe:
      return {{action.from, Task::observe, target_index(layout.observations, action.from)}};
    case RoverActionKind::navigate: break;
  }
  return {};
}

}  // namespace explica::stages::rover
