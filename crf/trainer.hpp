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
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/model.hpp"
#include "crf/trainer_options.hpp"
#include "formats/records.hpp"

namespace explica::crf {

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
