#pragma once
// The cv stage: k-fold cross-validation of the CRF, grouped by source problem, over a grid of
// candidate models (feature template sets x L2 weights c2), and the choice of one candidate.
// Output: one CvResult record (formats/records.hpp) per candidate, in grid order (template sets
// outer, c2 inner), each with its per-fold and mean ± sd figures; exactly one is `selected`.
//
// Grouping: every sequence carries the group_id of its source problem (the generator sets it;
// permute copies it to every renamed copy; featurize and crf::Dataset keep it), and the folds are
// crf::assign_group_folds' — all sequences of a group in one fold, folds balanced by item count,
// deterministic for (data, folds, seed).  So a model is never tested on a renaming of a problem
// it trained on, which would flatter every figure below.  Every candidate sees the same folds.
//
// Figures of one fold (its test part, predicted by a model trained on the other folds):
//  - accuracy: items (a_0 included) whose CRF label equals the gold one; under the pair scheme
//    both the current and the next label must be right.
//  - current_accuracy: items whose current label, a set, equals the gold one.
//  - theta_error, beta_error: mean over the fold's plans of |θ_CRF − θ*| and |β_CRF − β*|, θ and
//    β by the named measures (stages/measures/label_measures.hpp) from the decoded predicted and
//    gold labels; β is undefined under the current-only scheme.
// Mean ± sd over folds: the sample standard deviation (k - 1 in the denominator).
//
// Choice (decisions where the issue is silent):
//  - criterion "accuracy" (default): the highest mean accuracy; "theta_error" / "beta_error":
//    the lowest mean error.
//  - Exactly equal means: the larger c2 (the more regularized, simpler model), then the template
//    set listed first in the grid (the user's order of preference).
//
// Work: candidates x folds trainings, run as independent jobs on `threads` workers, each training
// single-threaded; the output is the same bytes for every thread count.  The corpus is held in
// the CRF's compact form (like the train stage); with plans as input each template set of the
// grid featurizes the plans once.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/trainer.hpp"
#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"

namespace explica::stages {

inline constexpr std::uint32_t kMaxCvFolds = 100;
inline constexpr std::size_t kMaxCvGrid = 64;  // candidates (template sets x c2 values)

struct CvParameters {
  std::uint32_t folds = 5;
  std::uint64_t seed = 1;
  std::vector<double> c2_grid = {1.0};
  // Plans input only: the template sets to featurize with (empty = "paper") and the label scheme.
  std::vector<FeatureTemplates> templates_grid;
  LabelScheme scheme = LabelScheme::Pair;
  crf::TrainerOptions trainer;  // every option but c2, which the grid sets; threads is ignored
  std::string criterion = "accuracy";
  std::string explicability = "eq6";
  std::string predictability = "eq7";
  unsigned threads = 1;  // parallel trainings (0 = one per core)
  // Called after each training (done of total), from the worker that ran it, under a lock:
  // progress display only; the output does not depend on it.
  std::function<void(std::size_t done, std::size_t total)> on_training;
};

// "0.01,0.1,1,10": finite values >= 0, no repeats, at most kMaxCvGrid.  Throws std::invalid_argument.
std::vector<double> parse_c2_grid(std::string_view text);
// Template sets separated by '|': "paper|ours|action,state,lifted" (each as featurize's
// `templates`); no repeats.  Throws std::invalid_argument.
std::vector<FeatureTemplates> parse_templates_grid(std::string_view text);
// "accuracy" | "theta_error" | "beta_error"; throws std::invalid_argument.
void check_cv_criterion(std::string_view criterion);
// "paper" / "ours" when the spec is one of them, else the spec itself (candidate names, reports).
std::string templates_name(const std::string& spec);

// Sequences already featurized (one template set, which every sequence must share; their label
// scheme is read from the labels).  Throws std::invalid_argument for bad data (unlabeled items,
// fewer groups than folds, mixed templates).
std::vector<formats::CvResult> cross_validate_sequences(formats::RecordSource<formats::FeatureSequence>& sequences,
                                                        const CvParameters& parameters);
// Labeled plans, featurized with each template set of the grid and the scheme.
std::vector<formats::CvResult> cross_validate_plans(formats::RecordSource<formats::LabeledPlan>& plans,
                                                    const CvParameters& parameters);

// The one selected record; throws std::invalid_argument naming `source` when there is none or
// more than one (a file that is not a cv output).
const formats::CvResult& selected_candidate(const std::vector<formats::CvResult>& results, const std::string& source);

}  // namespace explica::stages
