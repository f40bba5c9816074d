#pragma once
// The interface every labeler implements (the label stage's, stages/label.hpp, and the ones of
// the domains, stages/rover/rover_multilabel.hpp, ...): what a person watching a plan says of each
// action.  Here, below the label stage, so that a domain's labeler includes only this interface
// and never the stage that picks labelers by name.
#include <string>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages {

// One labeler, reusable across plans (the rover and blocks labelers cache the exact distances of
// the last few layouts, so memory does not grow with the corpus).  The score stage uses it for the ground truth θ*, β*.
class PlanLabeler {
 public:
  virtual ~PlanLabeler() = default;
  virtual const std::string& name() const = 0;  // what LabeledPlan.labeler records
  // labels[0] is a_0; size = plan.actions.size() + 1.  Throws std::invalid_argument.
  virtual std::vector<formats::StepLabel> label(const formats::Plan& plan) = 0;
  // False when an import has no labels for this plan.
  virtual bool has_labels_for(const formats::Plan&) const { return true; }
  // The records written for one plan: one, {plan, label(plan), name()}, except for a panel.
  virtual std::vector<formats::LabeledPlan> label_records(formats::Plan plan);
};

}  // namespace explica::stages
