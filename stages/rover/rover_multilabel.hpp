#pragma once
// A multi-label rover labeler (the paper's L = 2^T, §III.A: "When an action label includes
// multiple task labels, the action is interpreted as contributing to multiple tasks"): the
// person of rover_labeler.hpp who, where one move serves targets of two tasks at once, says so
// instead of calling it inexplicable.  Labeler name "rover-multilabel" (stages/label.hpp).
//
// Rules — rover_labeler.hpp's, with sets where that labeler breaks a tie between tasks with ∅:
//  - Current label of a navigate that brings G nearer: the set of the tasks of the closest
//    targets it approaches.  One task when they agree (as the oracle), several when the closest
//    are of different tasks (the oracle: ∅).  load/unload/observe keep their one task; an action
//    that does not bring G nearer, or a move that approaches no target, is ∅.
//  - Next label (∅ when the current one is ∅): the union, over the targets the action serves, of
//    the tasks of the closest targets left once that one is done (the paper: "a next label with
//    multiple task labels is interpreted as having multiple candidate tasks to achieve next").
//    ∅ when nothing is left.  a_0: the tasks of the closest targets from the start.
// So wherever this labeler gives an action a current label of at most one task, and a next
// label of at most one task, they are the oracle's; where it gives a set the oracle gave ∅
// (tested in tests/stages/multilabel_test.cpp).  Sets are sorted by task name.
//
// The geometry helpers repeat rover_labeler.cpp's few lines on purpose: the single-label L*
// stays exactly as it was (its outputs' bytes must not change), and the two labelers can evolve
// apart; the test above pins where they must agree.
#include <memory>
#include <string>
#include <vector>

#include "formats/records.hpp"
#include "stages/plan_labeler.hpp"
#include "stages/rover/rover_layout.hpp"
#include "stages/rover/rover_solver.hpp"

namespace explica::stages::rover {

inline constexpr std::string_view kMultiLabelLabeler = "rover-multilabel";

// labels[0] is a_0; size = actions + 1.  Throws RoverPlanError for an inapplicable action.
std::vector<formats::StepLabel> label_rover_plan_with_sets(const RoverLayout& layout,
                                                           const std::vector<std::string>& actions,
                                                           RoverDistanceCache& cache);

// The label stage's labeler of that name (stages/label.hpp) (plans must carry the "rover.layout" attribute).
std::unique_ptr<PlanLabeler> make_multilabel_rover_labeler();

}  // namespace explica::stages::rover
