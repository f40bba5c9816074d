#pragma once
// What a training is asked and what it reports, apart from how it runs (crf/trainer.hpp): the
// algorithm names, the options and their ranges, the per-iteration progress, the report.  Its
// own header so that the algorithms' interface (crf/training_algorithm.hpp) and the holdout
// scores can name these types without including the trainer, which includes them.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "formats/records.hpp"

namespace explica::crf {

// The training algorithms (crf/training_algorithm.hpp: one interface, one file per algorithm,
// one list).  Names as CRFsuite's, plus explica's Newton trainer; aliases as python-crfsuite's.
// L-BFGS stays the default: the Newton trainer reaches L-BFGS's final objective later on every
// corpus measured (CoNLL-2000 84 vs 54 CPU s, the fig3 plan corpus 8.6 vs 6.1 s; crf/README.md).
struct Algorithm {
  static constexpr const char* lbfgs = "lbfgs";    // L-BFGS (L2), OWL-QN when c1 > 0 (train_lbfgs.cpp)
  static constexpr const char* newton = "newton";  // trust-region Newton, L2 only (train_newton.cpp)
  static constexpr const char* l2sgd = "l2sgd";    // SGD with L2, CRFsuite's calibration (train_l2sgd.cpp)
  static constexpr const char* averaged_perceptron = "ap";  // train_averaged_perceptron.cpp
  static constexpr const char* passive_aggressive = "pa";   // PA, PA-I, PA-II (train_passive_aggressive.cpp)
  static constexpr const char* arow = "arow";      // AROW (train_arow.cpp)
};

// Label counts of a holdout evaluation (CRFsuite's holdout_evaluation): per label of the data
// set, items predicted right, predicted with it, and given it.
struct HoldoutScores {
  struct Label {
    std::string name;
    std::size_t match = 0, model = 0, reference = 0;
  };
  std::vector<Label> labels;
  std::size_t items = 0, items_correct = 0, sequences = 0, sequences_correct = 0;
};

struct TrainingProgress {
  int iteration = 0;
  double objective = 0;    // the batch objective; online algorithms: the epoch's loss
  double improvement = 0;  // relative, over the stopping window (NaN until it fills)
  double gradient_norm = 0;
  int evaluations = 0;
  std::size_t active_features = 0;
  double feature_norm = 0;    // ||w|| after the iteration
  int line_search_trials = 0; // lbfgs: evaluations of this iteration
  double step = 0;            // lbfgs: the line search's step; newton: ||s||
  double learning_rate = 0;   // l2sgd: eta of the epoch's last update
  std::uint64_t updates = 0;  // online algorithms: instances seen so far
  double seconds = 0;         // wall time since the previous report (the first: since training began)
  std::size_t features = 0;   // features trained (not held at 0)
  const HoldoutScores* holdout = nullptr;  // when TrainerOptions::holdout is not empty
};

struct TrainerOptions {
  std::string algorithm = Algorithm::lbfgs;  // a name (or alias) of training_algorithms()
  double c1 = 0;
  double c2 = 1;
  int memory = 6;
  // Unset: the algorithm's default (lbfgs, newton: none, 0; l2sgd 1000; ap, pa, arow 100).  For
  // lbfgs, newton and l2sgd 0 means until a stopping rule fires.
  std::optional<int> max_iterations;
  int period = 10;
  std::optional<double> delta;    // unset: 1e-5 (l2sgd: 1e-6)
  std::optional<double> epsilon;  // unset: 1e-5 (ap, pa, arow: 0, their mean-loss test)
  int max_line_search = 20;
  std::string line_search = "MoreThuente";  // CRFsuite's name; explica has one line search (train_lbfgs.cpp)
  double cg_tolerance = 0.1;  // newton: CG stops at this fraction of the initial (preconditioned) residual
  bool preconditioner = true; // newton: CHOLMOD Fisher preconditioner (false: plain truncated CG)
  unsigned threads = 1;
  FeatureOptions features;
  // The numeric options only one algorithm declares (calibration.eta, type, c, variance, seed,
  // ...; training_algorithm.hpp), by name; unset ones take the declaring algorithm's default.
  std::map<std::string, double, std::less<>> algorithm_options;
  // Sequences evaluated after every iteration, their scores given to on_iteration (CRFsuite's
  // holdout group); never trained on.
  std::vector<std::uint32_t> holdout;
  // Called after every iteration; return false to stop early (the model so far is kept).
  std::function<bool(const TrainingProgress&)> on_iteration;
};

struct TrainingReport {
  std::string algorithm;
  int iterations = 0;
  int evaluations = 0;
  int hessian_products = 0;  // newton: CG iterations in all
  double preconditioner_seconds = 0;  // newton: CPU s assembling and factoring the CHOLMOD preconditioner
  double objective = 0;
  std::string stop_reason;
  std::size_t features = 0;
  std::size_t active_features = 0;
  std::size_t sequences = 0;
  std::size_t items = 0;
  // What the algorithm adds to the model file's `training` list (l2sgd: its calibrated t0).
  std::vector<formats::KeyValue> algorithm_values;
  // What goes into a model file's `training` list: options and outcome, no times.
  std::vector<formats::KeyValue> key_values(const TrainerOptions& options) const;
};

// The one table of the numeric trainer options' ranges (issue 24, item 7): the crf layer
// checks against it (validate_trainer_options) and the pipelines' trainer parameter table
// (pipelines/stage_adapters/shared_parameters.cpp) is built from it, so `train -p` and a
// pipeline refuse exactly what the trainer refuses, with the same bounds.
struct TrainerOptionRange {
  const char* name;           // the set_trainer_option() name
  bool integer = false;
  double min = 0;
  double max = std::numeric_limits<double>::max();  // the largest double: no upper bound (finite)
  bool min_excluded = false;  // (min, ...: e.g. epsilon > 0
  bool max_excluded = false;
};
const std::vector<TrainerOptionRange>& trainer_option_ranges();
const TrainerOptionRange* find_trainer_option_range(const std::string& name);

}  // namespace explica::crf
