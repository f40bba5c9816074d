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
//
// RoverJudgement (the simulated annotator panels of stages/label_panel.hpp): the same rules seen
// by a person who judges differently.  The default judgement is the exact labeler above, byte for
// byte.  The deviations:
//  - distance = straight_line: "closest" and "brings nearer" compare straight-line (Euclidean)
//    distances between cell centres instead of grid paths (progress |P(s)| stays exact: the
//    person still sees whether the rover gets closer to done).  On a 4-neighbour grid the set of
//    targets a move approaches is the same; the ranking is not (a target 2 cells right and 2 up
//    is nearer than one 3 cells right), and grid ties break.
//  - next = greedy: the next label is the task of the target closest to where the rover stands
//    after a_i, among the targets of s_i other than the cells a_i serves, without imagining the
//    current task done (a person who does not plan ahead: on the way to a resource, another
//    resource nearby looks like the next thing to do, though the rover will be loaded).
//  - tie_preference: on a tie between targets of different tasks, the most preferred task present
//    (a list of task names, most preferred first; tasks not listed come last, in the order
//    COLLECT, STORE, OBSERVE) instead of ∅.  Empty = ∅ on ties (the exact labeler).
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

enum class RoverDistance { grid, straight_line };
enum class RoverNextGuess { optimal, greedy };

struct RoverJudgement {
  RoverDistance distance = RoverDistance::grid;
  RoverNextGuess next = RoverNextGuess::optimal;
  std::vector<std::string> tie_preference;  // task names, most preferred first; empty = ∅ on ties
};

// The rover's task names, in the order noise draws them (stages/label_panel.hpp).
std::vector<std::string> rover_tasks();

// labels[0] is a_0; size = actions + 1.  Throws RoverPlanError for an inapplicable action.
std::vector<formats::StepLabel> label_rover_plan(const RoverLayout& layout, const std::vector<std::string>& actions,
                                                 RoverDistanceCache& cache);
// The same plan judged by a deviating person; label_rover_plan(..) == this with RoverJudgement{}.
// Throws std::invalid_argument for an unknown task in tie_preference.
std::vector<formats::StepLabel> label_rover_plan(const RoverLayout& layout, const std::vector<std::string>& actions,
                                                 RoverDistanceCache& cache, const RoverJudgement& judgement);

}  // namespace explica::stages::rover
