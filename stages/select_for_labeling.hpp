#pragma once
// The select_for_labeling stage: how many labels does a model need when the plans to label are
// chosen by the model's uncertainty (stages/label_uncertainty.hpp, what `explica serve --order
// uncertainty` does), against a random order?  A simulation of a labeling study: the pool's
// labels exist already (a simulated panel labeled every plan) but are revealed only when the
// loop "asks" for a plan.
//
// How rounds are expressed (a decision; the issue left it open): the stage runs the whole loop
// inside, over its two inputs, rather than as a pipeline of one step per round.  A round depends
// on the model of the round before, so rounds are sequential anyway; one step keeps the pipeline
// short, the run cached as one unit, and the rounds' parameters in one place.
//
// Inputs: `pool` (LabeledPlan, labeled by a panel: every record carries the panel's sequences,
// stages/measures/panel_truth.hpp; records sharing a plan_id are one plan) and `test`
// (LabeledPlan, held out).  Per repetition r = 0 .. repetitions-1:
//  1. Who labels: each pool plan is labeled by ONE annotator of the panel, drawn from (seed, r,
//     plan_id) — as in a study where each plan goes to one person (`serve --overlap 1`).  The
//     draw does not depend on the strategy, so strategies are compared on the same labels.
//     labels = record: the record's own labels instead (a majority vote, an exact labeler).
//  2. Seed set: the first `seed_plans` plans of a seeded shuffle of the pool (the same for every
//     strategy of the repetition).
//  3. Rounds: train a CRF on the labeled plans (the round before's model as the starting point,
//     crf::train's `initial`; the objective is convex, so this changes the time, not the optimum
//     beyond the trainer's tolerance), measure it on the test plans, then add `batch` plans:
//       uncertainty  the highest-ranked unlabeled plans (rank_by_uncertainty: `measure`, density
//                    weight `density` = β);
//       random       the next plans of the repetition's shuffle.
//     Until the pool is exhausted or `max_rounds` rounds were measured.
//  4. "all": one model trained on the whole pool (with the repetition's labels): the reference
//     whose error, +10 %, is the report's target.
// Measured on the test plans (the cv stage's figures, stages/cv.hpp): theta_error, beta_error =
// mean over plans of |θ_CRF − θ*|, |β_CRF − β*| with θ*, β* the panel mean (the record's labels
// without a panel); accuracy = items whose predicted label equals the gold one (the panel's
// majority, a_0 included); current_accuracy on the current label only.  Labeled actions: the
// steps an annotator labeled, a_0 included (its next label is asked too): actions + 1 per plan.
//
// Output: one LabelBudgetPoint per (repetition, strategy, round) and one "all" point per
// repetition, in that order (repetition, then "all", then the strategies as listed, rounds
// ascending).  Jobs (repetition x strategy) run on `threads` workers, each training
// single-threaded; the same bytes for any count.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "crf/trainer.hpp"
#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/label_encoding.hpp"
#include "stages/label_uncertainty.hpp"
#include "stages/plan_features.hpp"

namespace explica::stages {

struct LabelBudgetPoint {
  static constexpr std::string_view type_name = "LabelBudgetPoint";
  static constexpr std::uint32_t schema_version = 1;
  std::string strategy;                 // "uncertainty", "random" or "all"
  std::string measure;                  // uncertainty's φ ("entropy", ...); "" otherwise
  double density_beta = 0;              // uncertainty's density exponent β
  std::uint32_t repetition = 0;
  std::uint32_t round = 0;              // 0: the seed set
  std::uint64_t labeled_plans = 0;      // so far
  std::uint64_t labeled_actions = 0;    // so far, a_0 included
  std::uint64_t pool_plans = 0;
  std::uint64_t pool_actions = 0;
  std::uint64_t test_plans = 0;
  std::string templates;                // feature templates of the model (canonical spec)
  std::string labels_from;              // "annotator" (one of the panel per plan) or "record"
  double theta_error = formats::kUndefined;
  double beta_error = formats::kUndefined;  // undefined under the current-only scheme
  double accuracy = formats::kUndefined;
  double current_accuracy = formats::kUndefined;
  // The plans this round added and why: plan_id -> "score=… uncertainty=… density=…" (uncertainty),
  // "position=…" (random); empty for round 0 and "all".
  std::vector<formats::KeyValue> chosen;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("strategy", self.strategy);
    v("measure", self.measure);
    v("density_beta", self.density_beta);
    v("repetition", self.repetition);
    v("round", self.round);
    v("labeled_plans", self.labeled_plans);
    v("labeled_actions", self.labeled_actions);
    v("pool_plans", self.pool_plans);
    v("pool_actions", self.pool_actions);
    v("test_plans", self.test_plans);
    v("templates", self.templates);
    v("labels_from", self.labels_from);
    v("theta_error", self.theta_error);
    v("beta_error", self.beta_error);
    v("accuracy", self.accuracy);
    v("current_accuracy", self.current_accuracy);
    v("chosen", self.chosen);
  }
};

// Makes `explica records cat` and DDS readers know LabelBudgetPoint (idempotent).

inline constexpr std::uint32_t kMaxLabelBudgetRepetitions = 100;

struct LabelBudgetParameters {
  std::vector<std::string> strategies = {"uncertainty", "random"};
  UncertaintyMeasure measure = UncertaintyMeasure::entropy;
  double density_beta = 1;
  std::size_t density_reference = kDefaultDensityReference;
  std::uint32_t seed_plans = 5;
  std::uint32_t batch = 5;
  std::uint32_t max_rounds = 0;  // 0: until the pool is exhausted
  std::uint32_t repetitions = 5;
  std::uint64_t seed = 1;
  bool labels_from_annotator = true;  // false: the record's own labels
  FeatureTemplates templates;
  LabelScheme scheme = LabelScheme::Pair;
  crf::TrainerOptions trainer;  // threads is ignored: each job trains on one
  std::string explicability = "eq6";
  std::string predictability = "eq7";
  unsigned threads = 1;  // parallel jobs (0 = one per core)
};

// Throws std::invalid_argument for bad parameters or inputs (an empty pool or test set, a pool
// smaller than the seed set, labels that do not fit the plans).
std::vector<LabelBudgetPoint> simulate_label_budget(formats::RecordSource<formats::LabeledPlan>& pool,
                                                    formats::RecordSource<formats::LabeledPlan>& test,
                                                    const LabelBudgetParameters& parameters);

}  // namespace explica::stages
