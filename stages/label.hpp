#pragma once
// The label stage: Plan records in, LabeledPlan records out (same order), labels by a named
// labeler:
//   "rover-oracle"         the rover ground truth L* (stages/rover/rover_labeler.hpp); the plan's
//                          problem must carry the "rover.layout" attribute
//   "rover-multilabel"     the same person, who labels a move serving two tasks with the set
//                          (stages/rover/rover_multilabel.hpp; the paper's L = 2^T)
//   "blocks-uniform-cost"  the blocks simulated human (stages/blocks/blocks_labeler.hpp); needs
//                          "blocks.layout"
//   "causal"               the domain-independent simulated human (stages/causal_labeler.hpp):
//                          labels from the plan's causal links to the public goal, tasks from
//                          the problem's task set (stages/task_set.hpp); any domain
//   "panel"                simulated annotators, each deviating from the exact labeler of the
//                          plan's domain in its own seeded way (stages/label_panel.hpp): one
//                          record per annotator or one majority vote per plan; over the causal
//                          labeler for domains other than rover and blocks (or base = causal)
//   "import:<source>"      labels given by people, matched by plan_id; the caller reads the file
//                          (formats/label_files.hpp) and passes the labels in `imported` — a
//                          stage opens no files.  LabeledPlan.labeler = "human:<source>".
// Plans whose status is not "solved" have no plan to label and are skipped.  A plan with an
// inapplicable action, or imported labels whose count is not actions + 1, is an error naming
// the plan (std::invalid_argument).  Plans are labeled on `threads` workers, each with its own
// labeler (stages/ordered_parallel_map.hpp); output in input order, byte-identical for every
// thread count.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/label_panel.hpp"
#include "stages/measures/panel_truth.hpp"
#include "stages/plan_labeler.hpp"

namespace explica::stages {

struct LabelParameters {
  std::string labeler = "rover-oracle";
  std::map<std::string, std::vector<formats::StepLabel>> imported;  // plan_id -> labels, for "import:"
  bool skip_plans_without_imported_labels = false;  // else such a plan is an error
  PanelParameters panel;                             // for "panel"
  // A tasks text (stages/task_set.hpp) attached to every plan before it is labeled, so that the
  // labeler and every later stage read this task set; empty = each problem's own or the default.
  std::string tasks;
  std::string tasks_source = "tasks";                // names the text in errors
  unsigned threads = 0;                             // 0 = one per core
};

struct LabelSummary {
  std::uint64_t labeled = 0;
  std::uint64_t skipped_unsolved = 0;
  std::uint64_t skipped_without_labels = 0;
  std::uint64_t records = 0;                 // written: labeled x annotators for a panel's "each"
  measures::PanelAgreement agreement;        // a panel's agreement over the plans labeled
  PanelJudgementCounts judged;               // a panel's plans by the rule that judged them
};

// The labelers implement stages/plan_labeler.hpp's PlanLabeler.
// Throws std::invalid_argument for an unknown labeler name.
std::unique_ptr<PlanLabeler> make_plan_labeler(const LabelParameters& parameters);
std::vector<std::string> plan_labeler_names();  // "rover-oracle", ..., "causal", "panel", "import:<source>"

LabelSummary label(formats::RecordSource<formats::Plan>& plans, formats::RecordSink<formats::LabeledPlan>& out,
                   const LabelParameters& parameters);

}  // namespace explica::stages
