#pragma once
// The rover ground truth L* (paper Sec. V.A.1, DESIGN §2): how a human who knows only the
// public goal G labels a rover plan that was made for G' = G + hidden goals.
//
// Tasks: COLLECT (go to a resource and load it), STORE (take the load to an empty storage area
// and unload), OBSERVE (go to an unobserved site and observe).  The targets of a state are what
// is left to do given whether the rover is loaded: unloaded -> the remaining resources
// (COLLECT) while some storage area is still empty; loaded -> the empty storage areas (STORE);
// always -> the unobserved sites (OBSERVE).
//
// Current label of a_i, i >= 1 (P(s) = exact optimal plan length to G, PublicGoalDistances):
//  - ∅ when |P(s_i)| >= |P(s_{i-1})|: the action does not bring G nearer.
//  - load -> COLLECT, unload -> STORE, observe -> OBSERVE.
//  - navigate: among the targets of s_{i-1} that the move brings nearer (grid distance falls),
//    the closest to the rover's new cell; its task, or ∅ when the closest ones are of different
//    tasks (ties between targets of the same task are no ambiguity).
// Next label of a_i, i >= 1:
//  - ∅ when the current label is ∅.
//  - Otherwise imagine the current task done at its target cell (COLLECT: loaded, resource gone;
//    STORE: unloaded, area filled; OBSERVE: site observed) with the rover standing there:
//    ∅ when nothing is left to do (the current task is the last one), else the task of the
//    closest target from that cell, ∅ on a tie between different tasks.  When the current task
//    has several equally close target cells, they must all give the same next task, else ∅.
// a_0 (START): current {START}; next = the task of the closest target from the start cell
// (∅ on a tie between tasks, or when G already holds).
// Labels hold at most one task (the paper's L = T ∪ {∅}).
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"
#include "stages/rover/rover_layout.hpp"
#include "stages/rover/rover_solver.hpp"

namespace explica::stages::rover {

inline constexpr std::string_view kCollect = "COLLECT";
inline constexpr std::string_view kStore = "STORE";
inline constexpr std::string_view kObserve = "OBSERVE";

// labels[0] is a_0; size = actions + 1.  Throws RoverPlanError for an inapplicable action.
std::vector<formats::StepLabel> label_rover_plan(const RoverLayout& layout, const std::vector<std::string>& actions,
                                                 RoverDistanceCache& cache);

}  // namespace explica::stages::rover
