#pragma once
// One interface for the CRF's training algorithms, one file per algorithm, one list (issue 34),
// in CRFsuite's shape: its train_lbfgs.c, train_l2sgd.c, train_averaged_perceptron.c,
// train_passive_aggressive.c and train_arow.c sit behind crfsuite_train_internal and one switch.
//
// crf::train (crf/trainer.cpp) builds what every algorithm shares -- the feature index of the
// training sequences, the starting weights (zero, or a resumed model's), the features held at 0
// -- and hands it over as a TrainingProblem; the algorithm overwrites the weights and says how it
// went (TrainingOutcome).  Its parameters are declared once, here, with CRFsuite's names, help
// texts and defaults: `explica train -p`, the train stage's parameter table, `explica stages`
// and Python's Trainer (params(), help(), get_params()) all read them from this list.
//
// Adding a trainer: a file crf/train_NAME.cpp defining a TrainingAlgorithm, and its line in
// training_algorithms() (crf/training_algorithms.cpp).  docs/extending.md walks through it.
#include <chrono>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/quasi_newton.hpp"
#include "crf/trainer_options.hpp"
#include "formats/records.hpp"

namespace explica::crf {

// One parameter an algorithm reads.  Either one of the shared options (c1, c2, num_memories,
// max_iterations, period, delta, epsilon, linesearch, max_linesearch: TrainerOptions' typed
// fields, ranges in trainer_option_ranges()), whose default_value, when not NaN, is this
// algorithm's default of an option left unset (max_iterations, delta, epsilon); or an option the
// algorithm declares itself (`own`: calibration.eta, type, c, variance, seed, ...), kept in
// TrainerOptions::algorithm_options, with its range and default here.  Several algorithms may
// declare the same own name (seed) with the same range and default.
struct AlgorithmParameter {
  const char* name;
  const char* help;  // CRFsuite's help text where CRFsuite has the parameter
  double default_value = std::numeric_limits<double>::quiet_NaN();
  bool own = false;
  TrainerOptionRange range{};  // own only (range.name is name)
  bool crfsuite = true;        // one of CRFsuite's parameters (python-crfsuite's Trainer.params() lists it)
};

// What an algorithm trains on.  The weights it is given hold the starting point (disabled
// features at 0); it must keep the disabled features at 0.
class TrainingProblem {
 public:
  TrainingProblem(const Dataset& data, std::span<const std::uint32_t> sequences, const FeatureIndex& index,
                  std::vector<std::uint32_t> disabled, const TrainerOptions& options);
  const Dataset& data;
  std::span<const std::uint32_t> sequences;  // the training sequences
  const FeatureIndex& index;
  const std::vector<std::uint32_t> disabled;  // ascending
  const TrainerOptions& options;
  // The shared options as this algorithm resolves them (an unset option takes its default).
  int max_iterations() const;
  double delta() const;
  double epsilon() const;
  // An own option of the algorithm (TrainerOptions::algorithm_options, else its default).
  double option(std::string_view name) const;
  // Per feature: 1 when disabled (for the online algorithms' sparse updates).
  std::vector<char> disabled_mask() const;
  // Reports a finished iteration: fills active_features (when 0), feature_norm and, when
  // options.holdout is set, the holdout scores of `w`, then calls options.on_iteration.  Returns
  // false when the callback asks to stop.  Cheap when nobody listens.
  bool report(TrainingProgress& progress, std::span<const double> w) const;

 private:
  mutable std::chrono::steady_clock::time_point last_report_ = std::chrono::steady_clock::now();
};

struct TrainingOutcome {
  std::string algorithm;  // the model file's name for what ran ("owlqn" when lbfgs has c1 > 0)
  int iterations = 0;
  int evaluations = 0;
  double objective = 0;
  std::string stop_reason;  // "delta", "epsilon", "max_iterations", "callback", ...
  int hessian_products = 0;
  double preconditioner_seconds = 0;
  std::vector<formats::KeyValue> values;  // what the algorithm adds to the model's training list
};

class TrainingAlgorithm {
 public:
  virtual ~TrainingAlgorithm() = default;
  virtual const char* name() const = 0;                   // "lbfgs", "ap", ...
  virtual std::vector<std::string> aliases() const { return {}; }  // "averaged-perceptron"
  virtual const char* description() const = 0;            // one line
  // In CRFsuite's order (python-crfsuite's params() lists the crfsuite ones after feature.*).
  virtual const std::vector<AlgorithmParameter>& parameters() const = 0;
  // Throws std::invalid_argument for options this algorithm cannot take (newton: c1 > 0).
  virtual void validate(const TrainerOptions&) const {}
  virtual TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& weights) const = 0;
  // The model file's `training` list.  The default: algorithm, the declared parameters, the
  // feature options, the data's sizes and the outcome; lbfgs and newton keep their older list
  // (batch_key_values), so their model files stay the same bytes.
  virtual std::vector<formats::KeyValue> key_values(const TrainerOptions& options, const TrainingReport& report) const;
};

// The one list, in the order `explica stages` shows them.
const std::vector<const TrainingAlgorithm*>& training_algorithms();
// By name or alias; nullptr when there is none.
const TrainingAlgorithm* find_training_algorithm(std::string_view name);
// Names and aliases, "lbfgs | newton | l2sgd | ap (averaged-perceptron) | ...", for messages.
std::string training_algorithm_names();

// A batch optimiser's iteration (crf/quasi_newton.hpp's IterationInfo, which TRON shares) as
// TrainingProgress, for lbfgs and newton.
inline TrainingProgress batch_progress(const IterationInfo& info) {
  TrainingProgress p;
  p.iteration = info.iteration;
  p.objective = info.objective;
  p.improvement = info.improvement;
  p.gradient_norm = info.gradient_norm;
  p.evaluations = info.evaluations;
  p.active_features = info.active;
  p.step = info.step;
  return p;
}

// The model-file list lbfgs and newton write (their options, the feature options, the outcome).
std::vector<formats::KeyValue> batch_key_values(const TrainerOptions& options, const TrainingReport& report);
// An option's resolved value for `algorithm`, as text (trainer_option_value's numbers).
std::string resolved_option_text(const TrainerOptions& options, const TrainingAlgorithm& algorithm,
                                 const AlgorithmParameter& parameter);

}  // namespace explica::crf
