#pragma once
// How often an annotator agrees with the others, over the steps both labeled.
//
// A step agrees when both its current and its next label are the same set of tasks (∅ = the
// empty set; the order of a multi-label does not matter).  Over a plan, the annotator's steps
// are compared with every other annotator's label of the same step; across plans the counts
// add up, so plans with more shared steps weigh more.  "So far": unfinished plans count with the
// steps labeled until now.  The rate is agreed / compared, undefined (null on the page) when
// nobody else labeled any of the same steps.  Chance-corrected measures (Cohen's or Fleiss'
// kappa) need the label distribution per annotator; a raw rate is what the annotator can read
// at a glance while labeling, and the label file keeps everything for a kappa afterwards.
#include <map>
#include <string>
#include <vector>

namespace explica::pipelines::serve {

struct StepEntry {
  bool given = false;
  std::vector<std::string> current, next;
};
using AnnotatorSteps = std::vector<StepEntry>;                // index = step, 0 = a_0
using PlanAnnotations = std::map<std::string, AnnotatorSteps>;  // annotator -> steps

struct Agreement {
  std::size_t compared = 0;  // (step, other annotator) pairs both labeled
  std::size_t agreed = 0;
  std::size_t plans = 0;     // plans with at least one compared step
  bool defined() const { return compared > 0; }
  double rate() const { return compared ? static_cast<double>(agreed) / static_cast<double>(compared) : 0.0; }
};

bool same_label(const StepEntry& a, const StepEntry& b);
Agreement plan_agreement(const std::string& annotator, const PlanAnnotations& plan);
Agreement agreement_of(const std::string& annotator, const std::map<std::string, PlanAnnotations>& plans);

}  // namespace explica::pipelines::serve
