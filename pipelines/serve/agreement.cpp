// Agreement between annotators (agreement.hpp).
#include "pipelines/serve/agreement.hpp"

#include <algorithm>

namespace explica::pipelines::serve {
namespace {

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

bool same_label(const StepEntry& a, const StepEntry& b) {
  return sorted(a.current) == sorted(b.current) && sorted(a.next) == sorted(b.next);
}

Agreement plan_agreement(const std::string& annotator, const PlanAnnotations& plan) {
  Agreement result;
  const auto own = plan.find(annotator);
  if (own == plan.end()) return result;
  for (const auto& [other, steps] : plan) {
    if (other == annotator) continue;
    const std::size_t n = std::min(steps.size(), own->second.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!steps[i].given || !own->second[i].given) continue;
      ++result.compared;
      if (same_label(steps[i], own->second[i])) ++result.agreed;
    }
  }
  if (result.compared) result.plans = 1;
  return result;
}

Agreement agreement_of(const std::string& annotator, const std::map<std::string, PlanAnnotations>& plans) {
  Agreement total;
  for (const auto& [plan_id, plan] : plans) {
    const Agreement a = plan_agreement(annotator, plan);
    total.compared += a.compared;
    total.agreed += a.agreed;
    total.plans += a.plans;
  }
  return total;
}

}  // namespace explica::pipelines::serve
