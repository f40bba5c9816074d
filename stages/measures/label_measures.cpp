#include "stages/measures/label_measures.hpp"

#include <algorithm>
#include <stdexcept>

namespace explica::stages::measures {
namespace {

using formats::StepLabel;

// A label as a canonical set: sorted, without repeats.
std::vector<std::string> as_set(const std::vector<std::string>& label) {
  std::vector<std::string> set = label;
  std::sort(set.begin(), set.end());
  set.erase(std::unique(set.begin(), set.end()), set.end());
  return set;
}

std::size_t real_action_count(const std::vector<StepLabel>& labels) {
  return labels.empty() ? 0 : labels.size() - 1;
}

}  // namespace

double EquationSixExplicability::operator()(const std::vector<StepLabel>& labels) const {
  const std::size_t n = real_action_count(labels);
  if (n == 0) return 1.0;
  std::size_t explicable = 0;
  for (std::size_t i = 1; i <= n; ++i)
    if (!labels[i].current.empty()) ++explicable;
  return static_cast<double>(explicable) / static_cast<double>(n);
}

namespace {

// Eq. 7's count with its two per-action tests as parameters: which current labels count, and
// when a next label matches the current label of a_j.
template <class Counts, class Matches>
double predictability_count(const std::vector<StepLabel>& labels, Counts counts, Matches matches) {
  const std::size_t n = real_action_count(labels);
  if (n == 0) return 1.0;
  std::vector<std::vector<std::string>> current(n + 1), next(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    current[i] = i == 0 ? std::vector<std::string>{std::string(kStartLabel)} : as_set(labels[i].current);
    next[i] = as_set(labels[i].next);
  }
  // next_empty_from[i]: L²(a_k) = ∅ for every k in i..N (one backward pass instead of a loop per i).
  std::vector<char> next_empty_from(n + 2, 1);
  for (std::size_t k = n + 1; k-- > 0;) next_empty_from[k] = next_empty_from[k + 1] && next[k].empty();
  // first_change[i]: the first j > i with L(a_j) ≠ L(a_i), or N.  Runs of equal labels share it.
  std::vector<std::size_t> first_change(n + 1, n);
  for (std::size_t i = n; i-- > 0;)
    first_change[i] = current[i + 1] != current[i] ? i + 1 : first_change[i + 1];
  std::size_t predictable = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    if (!counts(current[i])) continue;
    if (matches(next[i], current[first_change[i]]) || next_empty_from[i]) ++predictable;
  }
  return static_cast<double>(predictable) / static_cast<double>(n + 1);
}

bool share_a_task(const std::vector<std::string>& a, const std::vector<std::string>& b) {  // both sorted
  auto i = a.begin(), j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (*i == *j) return true;
    *i < *j ? ++i : ++j;
  }
  return false;
}

}  // namespace

double EquationSevenPredictability::operator()(const std::vector<StepLabel>& labels) const {
  return predictability_count(
      labels, [](const std::vector<std::string>& current) { return current.size() == 1; },
      [](const std::vector<std::string>& next, const std::vector<std::string>& later) { return next == later; });
}

double SetLabelPredictability::operator()(const std::vector<StepLabel>& labels) const {
  return predictability_count(
      labels, [](const std::vector<std::string>& current) { return !current.empty(); },
      [](const std::vector<std::string>& next, const std::vector<std::string>& later) {
        return next == later || share_a_task(next, later);
      });
}

std::unique_ptr<ExplicabilityMeasure> make_explicability_measure(std::string_view name) {
  if (name == "eq6" || name == "default") return std::make_unique<EquationSixExplicability>();
  throw std::invalid_argument("unknown explicability measure '" + std::string(name) + "' (known: eq6)");
}

std::unique_ptr<PredictabilityMeasure> make_predictability_measure(std::string_view name) {
  if (name == "eq7" || name == "default") return std::make_unique<EquationSevenPredictability>();
  if (name == "eq7-sets") return std::make_unique<SetLabelPredictability>();
  throw std::invalid_argument("unknown predictability measure '" + std::string(name) + "' (known: eq7, eq7-sets)");
}

std::vector<std::string> explicability_measure_names() { return {"eq6"}; }
std::vector<std::string> predictability_measure_names() { return {"eq7", "eq7-sets"}; }

double explicability(const std::vector<StepLabel>& labels) { return EquationSixExplicability{}(labels); }
double predictability(const std::vector<StepLabel>& labels) { return EquationSevenPredictability{}(labels); }

}  // namespace explica::stages::measures
