#pragma once
// What a panel of simulated annotators (stages/label_panel.hpp) leaves on a labeled plan, and the
// two things computed from it: the ground truth θ*, β* of the plan (the mean over the panel) and
// the panel's agreement (Fleiss' κ, the share of actions the annotators disagree on).
//
// The label stage stores every annotator's label sequence in the plan's problem attribute
// "panel.labels": sequences separated by " | ", steps by one space, each step the CRF's pair
// label (stages/label_encoding.hpp: "START>COLLECT", "COLLECT>STORE", "->-").  Only labels travel,
// never an annotator's private parameters, and the feature templates read no attribute of it.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"
#include "stages/measures/label_measures.hpp"

namespace explica::stages::measures {

inline constexpr std::string_view kPanelLabelsAttribute = "panel.labels";

using LabelSequence = std::vector<formats::StepLabel>;

std::string encode_panel_labels(const std::vector<LabelSequence>& annotators);
std::vector<LabelSequence> decode_panel_labels(std::string_view text);  // throws std::invalid_argument
// The panel's sequences stored on a problem; empty when no panel labeled it.
std::vector<LabelSequence> panel_labels_of(const formats::Problem& problem);

// The ground truth of a plan labeled by a panel: the mean of the measure over the annotators.
double panel_mean(const ExplicabilityMeasure& measure, const std::vector<LabelSequence>& annotators);
double panel_mean(const PredictabilityMeasure& measure, const std::vector<LabelSequence>& annotators);

// Fleiss' κ over a corpus: each action a_1..a_N of each plan is one subject, rated by every
// annotator of the panel into one category (its label, or its pair label).  κ = (P̄ − P̄e)/(1 − P̄e)
// with P̄ the mean per-subject agreement and P̄e the agreement expected from the category shares;
// undefined (NaN) when every rating is the same category (P̄e = 1) or there are < 2 raters.
class FleissKappa {
 public:
  // One subject's ratings, one per annotator (the count must stay the same across subjects).
  void add(const std::vector<std::string>& ratings);
  double kappa() const;
  double disagreement() const;  // share of subjects whose ratings are not all the same
  std::uint64_t subjects() const { return subjects_; }
  unsigned raters() const { return raters_; }

 private:
  unsigned raters_ = 0;
  std::uint64_t subjects_ = 0, disagreeing_ = 0;
  double agreement_sum_ = 0;                    // Σ_i P_i
  std::map<std::string, std::uint64_t> totals_;  // category -> ratings over all subjects
};

// The agreement of a panel over a corpus: κ on the current label, on the next label and on the
// pair, and the share of actions with any disagreement in the pair.
struct PanelAgreement {
  FleissKappa current, next, pair;
  std::uint64_t plans = 0;
  void add(const std::vector<LabelSequence>& annotators);  // one plan
};

}  // namespace explica::stages::measures
