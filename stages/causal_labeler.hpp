#pragma once
// A domain-independent simulated human: labels the actions of any plan the planner reads from
// the plan's causal structure (planner/causal_links.hpp), the way plan-explanation tools say
// why an action is there.  The watcher knows the public goal G and the domain's task set
// (stages/task_set.hpp: which goal atoms each task is about); an action is explicable when a
// chain of causal links leads from it to an atom of G, and its task is that atom's task.
//
// Rules (labels[i] for a_i; a_1..a_N are the plan's steps):
//  - a_0 (START): current {START}; next = a_1's current label (∅ for an empty plan).
//  - Current label of a_i, i >= 1: among the atoms of G that a_i supports (causal_structure for
//    G: a chain of last-achiever links from a_i to the atom's goal link) and that belong to a
//    task, the nearest by chain distance (1 = a_i achieves the atom itself); on a tie the one
//    whose achiever comes first in the plan (GoalSupport::via, the smaller step), then the task
//    declared first.  Its task is the label.  ∅ when a_i supports no such atom: the action
//    serves nothing the watcher knows of (it serves only the hidden goal, or nothing: a detour).
//    When the task set's labels are sets (labels: sets), the label is the set of the tasks of
//    every such atom at the nearest distance (an action serving two tasks equally directly,
//    gripper's move carrying two balls of two tasks), in declaration order.
//  - Next label of a_i, 1 <= i < N: a_{i+1}'s current label (the task the watcher sees the robot
//    turn to next, ∅ included).  a_N's next is ∅: nothing is left to do, as the rover labeler's
//    last action says.
// Decisions: goal atoms true from the start (never touched) are served by no step; a public goal
// atom of no task is ignored (its achievers are ∅ unless they serve another atom); the plan must
// be applicable step by step (an error names the step), though it need not reach G.  Pure and
// deterministic: the same task, plan, goal and task set give the same labels.
#include <string>
#include <vector>

#include "formats/records.hpp"
#include "planner/task.hpp"
#include "stages/task_set.hpp"

namespace explica::stages {

inline constexpr std::string_view kCausalLabeler = "causal";

// What a causal watcher reads from a plan, for the panel's deviations (stages/label_panel.hpp,
// issue 31): the labels above, and per step a_i (index i - 1) the chain distance of the goal
// atom its label comes from (0: it serves no atom of G with a task) and whether it is part of a
// detour.  A step is a detour step when
//  - it lies inside a loop of states (s_{j-1} == s_k for some j <= i <= k: the plan comes back to
//    where it was, so nothing between served anything), or
//  - a later step a_k undoes it before anything used it: a_k deletes every fact a_i added that
//    was false before a_i and adds back every fact a_i deleted, and no step between them has a
//    precondition a_i added (then a_k is a detour step too).
// A move there and straight back is both; a move whose return trip enables a later pick is
// neither (something used where it went).  Decision: both steps of an undone pair are detour
// steps, so in "pick, drop, pick" all three are (the second pick undoes the drop, and s_1 ==
// s_3): a watcher sees two wasted actions and cannot tell which of the picks was the useful one.
// A step is a switch when the watcher sees the robot turn to another task while the one it was
// on is unfinished: walking the plan, the active task is the label of the first explained step
// (not ∅), and stays active until every atom of G belonging to it holds; a later step labeled
// with other tasks only (none of the active one's) before then is a switch (the active task
// stays).  Gripper's FF plan picks ball 2 while ball 1 is not delivered yet: a switch.
struct CausalReading {
  std::vector<formats::StepLabel> labels;  // causal_labels
  std::vector<std::size_t> distance;       // per step a_1..a_N
  std::vector<char> detour;                // per step a_1..a_N
  std::vector<char> switched;              // per step a_1..a_N
};
CausalReading causal_reading(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                             const std::vector<std::string>& public_goal, const TaskSet& tasks);

// An annotator who deviates from the causal reading (label_panel.hpp): a step whose chain
// distance is more than `horizon` (0: no horizon) is ∅ (the watcher does not follow chains that
// long), with `detours` a detour step is ∅, with `switches` a switch step is ∅ (the watcher
// expects one task at a time); the next labels are then taken again from the following step's
// current label (the last step's next stays ∅).
std::vector<formats::StepLabel> deviated_labels(const CausalReading& reading, std::size_t horizon, bool detours,
                                                bool switches = false);

// labels[0] is a_0; size = plan.size() + 1.  `plan` must be applicable in `task` (operator ids).
std::vector<formats::StepLabel> causal_labels(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                                              const std::vector<std::string>& public_goal, const TaskSet& tasks);

// The same for a Plan record on its problem's task (task_set_of(plan.problem) unless `tasks` is
// given).  Throws std::invalid_argument naming the plan and the first step that does not apply.
std::vector<formats::StepLabel> causal_labels(const planner::Task& task, const formats::Plan& plan,
                                              const TaskSet& tasks);
CausalReading causal_reading(const planner::Task& task, const formats::Plan& plan, const TaskSet& tasks);

}  // namespace explica::stages
