#pragma once
// Training a CRF on (a subset of) a data set.
//
//   crf::TrainerOptions options;            // CRFsuite's defaults: L-BFGS, c2 = 1, m = 6,
//   options.threads = 2;                    //   period 10, delta 1e-5
//   crf::TrainingReport report;
//   crf::Model model = crf::train(data, crf::all_sequences(data), options, nullptr, &report);
//
// Resuming: pass a previous model as `initial`; weights of features it shares with the new
// feature set (same attribute and label names) start from its values, the rest from 0.
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/model.hpp"
#include "formats/records.hpp"

namespace explica::crf {

// L-BFGS stays the default: the Newton trainer reaches L-BFGS's final objective later on every
// corpus measured (CoNLL-2000 84 vs 54 CPU s, the fig3 plan corpus 8.6 vs 6.1 s; crf/README.md).
enum class Algorithm {
  lbfgs,   // L-BFGS (L2), OWL-QN when c1 > 0 (crf/quasi_newton.hpp)
  newton,  // trust-region Newton: exact Hessian-vector products (crf/chain_hessian.hpp), CG
           // preconditioned by a CHOLMOD-factored sparse Fisher matrix
           // (crf/sparse_fisher_preconditioner.hpp, crf/trust_region_newton.hpp); L2 only
};

struct TrainingProgress {
  int iteration = 0;
  double objective = 0;
  double improvement = 0;  // relative, over the stopping window (NaN until it fills)
  double gradient_norm = 0;
  int evaluations = 0;
  std::size_t active_features = 0;
};

struct TrainerOptions {
  Algorithm algorithm = Algorithm::lbfgs;
  double c1 = 0;
  double c2 = 1;
  int memory = 6;
  int max_iterations = 0;  // 0: until a stopping rule fires
  int period = 10;
  double delta = 1e-5;
  double epsilon = 1e-5;
  int max_line_search = 20;
  double cg_tolerance = 0.1;  // newton: CG stops at this fraction of the initial (preconditioned) residual
  bool preconditioner = true; // newton: CHOLMOD Fisher preconditioner (false: plain truncated CG)
  unsigned threads = 1;
  FeatureOptions features;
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
  // What goes into a model file's `training` list: options and outcome, no times.
  std::vector<formats::KeyValue> key_values(const TrainerOptions& options) const;
};

// Upper bounds of the integer options: memory and period size vectors, the rest loops.
inline constexpr int kMaxTrainerMemory = 1024;
inline constexpr int kMaxTrainerPeriod = 1'000'000;
inline constexpr int kMaxTrainerLineSearch = 10'000;
inline constexpr unsigned kMaxTrainerThreads = 1024;

// Training went wrong in a way the options and data did not show beforehand (the objective
// became nan or infinite); no model is made.
class TrainingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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

// An option's value as set_trainer_option() reads it ("6", "1e-05", "lbfgs", "cholmod"), e.g.
// the defaults of a TrainerOptions{} that `explica stages` shows.  Throws for an unknown name.
std::string trainer_option_value(const TrainerOptions& options, const std::string& name);

// Throws std::invalid_argument "trainer option NAME = VALUE: must be ..." for the first option
// out of range: c1, c2, delta finite >= 0; epsilon finite > 0; num_memories 1..1024;
// max_iterations >= 0; period 1..10^6; max_linesearch 1..10^4; cg_tolerance in (0, 1);
// threads 0..1024 (0 runs as 1); newton with c1 > 0.
void validate_trainer_options(const TrainerOptions& options);

// Validates the options (validate_trainer_options) and the data's attribute values (finite)
// before training; throws TrainingError instead of returning a model with non-finite weights.
Model train(const Dataset& data, std::span<const std::uint32_t> sequences, const TrainerOptions& options,
            const Model* initial = nullptr, TrainingReport* report = nullptr);

// Sets one option from its CRFsuite-style name: c1, c2, num_memories, max_iterations, period,
// delta, epsilon, max_linesearch, feature.possible_states (0/1: all attribute x label pairs),
// feature.possible_transitions (0/1: all label pairs, default 1), feature.start_end (0/1, default
// 1), algorithm (lbfgs | newton), and for newton cg_tolerance (0.1) and preconditioner
// (cholmod | none).  CRFsuite's feature set is feature.possible_transitions=0
// feature.start_end=0.
// Throws std::invalid_argument for an unknown name or a bad value, and for algorithm newton
// with c1 > 0 (Newton needs a smooth objective; L1 is OWL-QN's, algorithm lbfgs); `options` are
// then left as they were.
void set_trainer_option(TrainerOptions& options, const std::string& name, const std::string& value);

}  // namespace explica::crf
