#include "stages/measures/panel_truth.hpp"

#include <cmath>
#include <stdexcept>

#include "stages/label_encoding.hpp"

namespace explica::stages::measures {

std::string encode_panel_labels(const std::vector<LabelSequence>& annotators) {
  std::string text;
  for (std::size_t k = 0; k < annotators.size(); ++k) {
    if (k) text += " | ";
    for (std::size_t i = 0; i < annotators[k].size(); ++i) {
      if (i) text += ' ';
      text += encode_step_label(annotators[k][i], LabelScheme::Pair);
    }
  }
  return text;
}

std::vector<LabelSequence> decode_panel_labels(std::string_view text) {
  std::vector<LabelSequence> annotators(1);
  std::size_t start = 0;
  while (start < text.size()) {
    auto end = text.find(' ', start);
    if (end == std::string_view::npos) end = text.size();
    const auto token = text.substr(start, end - start);
    if (token == "|") {
      annotators.emplace_back();
    } else if (!token.empty()) {
      annotators.back().push_back(decode_step_label(token, LabelScheme::Pair));
    }
    start = end + 1;
  }
  for (const auto& a : annotators)
    if (a.size() != annotators.front().size() || a.empty())
      throw std::invalid_argument("panel.labels: annotators with different numbers of labels");
  return annotators;
}

std::vector<LabelSequence> panel_labels_of(const formats::Problem& problem) {
  for (const auto& kv : problem.attributes)
    if (kv.key == kPanelLabelsAttribute) return decode_panel_labels(kv.value);
  return {};
}

double panel_mean(const ExplicabilityMeasure& measure, const std::vector<LabelSequence>& annotators) {
  double sum = 0;
  for (const auto& a : annotators) sum += measure(a);
  return annotators.empty() ? NAN : sum / double(annotators.size());
}

double panel_mean(const PredictabilityMeasure& measure, const std::vector<LabelSequence>& annotators) {
  double sum = 0;
  for (const auto& a : annotators) sum += measure(a);
  return annotators.empty() ? NAN : sum / double(annotators.size());
}

void FleissKappa::add(const std::vector<std::string>& ratings) {
  if (subjects_ == 0) raters_ = static_cast<unsigned>(ratings.size());
  if (ratings.size() != raters_) throw std::invalid_argument("Fleiss' kappa: every subject needs the same raters");
  std::map<std::string, std::uint64_t> counts;
  for (const auto& r : ratings) ++counts[r];
  ++subjects_;
  if (counts.size() > 1) ++disagreeing_;
  if (raters_ >= 2) {
    double agree = 0;
    for (const auto& [category, n] : counts) {
      agree += double(n) * double(n - 1);
      totals_[category] += n;
    }
    agreement_sum_ += agree / (double(raters_) * double(raters_ - 1));
  }
}

double FleissKappa::kappa() const {
  if (subjects_ == 0 || raters_ < 2) return NAN;
  const double ratings = double(subjects_) * double(raters_);
  double expected = 0;
  for (const auto& [category, n] : totals_) expected += (double(n) / ratings) * (double(n) / ratings);
  if (expected >= 1) return NAN;
  const double observed = agreement_sum_ / double(subjects_);
  return (observed - expected) / (1 - expected);
}

double FleissKappa::disagreement() const { return subjects_ ? double(disagreeing_) / double(subjects_) : NAN; }

void PanelAgreement::add(const std::vector<LabelSequence>& annotators) {
  if (annotators.empty()) return;
  ++plans;
  for (std::size_t i = 1; i < annotators.front().size(); ++i) {
    std::vector<std::string> c, n, p;
    for (const auto& a : annotators) {
      c.push_back(encode_label_set(a[i].current));
      n.push_back(encode_label_set(a[i].next));
      p.push_back(c.back() + ">" + n.back());
    }
    current.add(c);
    next.add(n);
    pair.add(p);
  }
}

}  // namespace explica::stages::measures
