#include "stages/plan_labeler.hpp"

#include <utility>

namespace explica::stages {

std::vector<formats::LabeledPlan> PlanLabeler::label_records(formats::Plan plan) {
  std::vector<formats::LabeledPlan> records(1);
  records[0].labels = label(plan);
  records[0].plan = std::move(plan);
  records[0].labeler = name();
  return records;
}

}  // namespace explica::stages
