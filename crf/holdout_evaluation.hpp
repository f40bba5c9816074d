#pragma once
// Scores of the weights being trained on held-out sequences, after each iteration (CRFsuite's
// holdout_evaluation): Viterbi labels compared with the given ones, counted per label.  Used by
// every training algorithm through TrainingProblem::report (crf/training_algorithm.hpp).
#include <cstdint>
#include <span>

#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/trainer_options.hpp"

namespace explica::crf {

HoldoutScores evaluate_holdout(const Dataset& data, std::span<const std::uint32_t> sequences, const FeatureIndex& index,
                               std::span<const double> weights);

}  // namespace explica::crf
