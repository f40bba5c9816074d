#pragma once
// What the labeling page draws: one plan as a person watches it unfold, as JSON.
//
//   {"plan_id", "domain", "view": "rover" | "blocks" | "generic", "tasks": [...],
//    "actions": ["(navigate l0 l1)", ...],           a_1 .. a_N
//    "scene": {...},                                 what does not change (the rover grid)
//    "states": [{...}, ...]}                         s_0 .. s_N, what the view draws at each step
//
// rover:  scene {width, height, cell_names, resources, storage, observations, obstacles} (cells,
//         row-major);
//         state {rover, loaded, resources (left), stored, observed}.  The rover domain has no
//         obstacles, so "obstacles" is always empty; it is there so that a layout with walls
//         would draw without a format change.  Hidden goals are not shown: the paper's subjects
//         knew only the public goal G, and so must the annotator.
// blocks: scene {tower_height}; state {stacks: [[bottom .. top block names]], held, declared}.
//         Heavy blocks are not marked: the human cannot tell them apart (paper Sec. V.B).
// generic (any other PDDL domain, or `view = generic`): state {atoms, added, deleted}, the
//         fluent atoms true in s_i and what a_i added to and deleted from s_{i-1}.
//
// The domain's task set (stages/task_set.hpp): rover COLLECT/STORE/OBSERVE, heavy-blocks
// BUILD-TOWER, any other domain its own (its problem's "tasks" attribute, declared once in a
// tasks file, else one task per goal predicate); the set the caller gives (`explica serve
// --tasks`) replaces them on any domain.  "label_sets": true when the set's labels are sets (labels: sets, L = 2^T):
// the page then lets an annotator choose several tasks for one label.  Throws
// std::invalid_argument naming the plan when a plan cannot be simulated.
#include <set>
#include <string>
#include <vector>

#include "formats/json_view.hpp"
#include "formats/records.hpp"

namespace explica::pipelines::serve {

enum class ViewKind { automatic, generic };

// The task names of `plan`'s domain, in the order the page shows them; `given` when not empty.  `label_sets`, when not null, says whether labels are
// sets (given_sets for `given`, else the plan's task set's).
std::vector<std::string> domain_tasks(const formats::Plan& plan, const std::vector<std::string>& given,
                                      bool given_sets = false, bool* label_sets = nullptr);

formats::Json plan_view(const formats::Plan& plan, const std::vector<std::string>& tasks, ViewKind kind,
                        bool label_sets = false);

}  // namespace explica::pipelines::serve
