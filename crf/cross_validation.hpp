#pragma once
// k-fold cross-validation grouped by Dataset::group_ids: all sequences of a group (e.g. the
// name permutations of one source problem) fall in the same fold, so no fold is tested on a
// variant of something it trained on.
//
// Fold assignment is deterministic for (data, k, seed): groups are ordered by a hash of
// (seed, group id) and each goes to the fold with the fewest items so far (lowest fold on ties).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/metrics.hpp"
#include "crf/trainer.hpp"

namespace explica::crf {

struct CrossValidationOptions {
  std::size_t folds = 5;
  std::uint64_t seed = 0;
  TrainerOptions trainer;
  // Called after each fold (progress display).
  std::function<void(std::size_t fold, const TrainingReport&)> on_fold;
};

struct FoldResult {
  std::size_t train_sequences = 0, test_sequences = 0, test_items = 0, test_groups = 0;
  double accuracy = 0;
  std::map<std::string, LabelScore> labels;
  ChunkScore chunks;
  TrainingReport training;
};

struct MeanSd {
  double mean = 0, sd = 0;  // sd: sample standard deviation over folds (0 for one fold)
};

struct LabelSummary {
  MeanSd precision, recall, f1;
};

struct CrossValidationResult {
  std::vector<FoldResult> folds;
  MeanSd accuracy;
  MeanSd chunk_f1;
  std::map<std::string, LabelSummary> labels;  // over folds in which the label occurs (gold or predicted)
};

// Fold of every sequence; throws std::invalid_argument when there are fewer groups than folds.
std::vector<std::uint32_t> assign_group_folds(const Dataset& data, std::size_t folds, std::uint64_t seed);

CrossValidationResult cross_validate(const Dataset& data, const CrossValidationOptions& options);

MeanSd mean_sd(const std::vector<double>& values);

}  // namespace explica::crf
