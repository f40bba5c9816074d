// The one list of training algorithms (CRFsuite's switch in crfsuite_train.c): each is defined in
// its own crf/train_NAME.cpp.  Adding one: its file, and its two lines here.
#include <string>

#include "crf/training_algorithm.hpp"

namespace explica::crf {

const TrainingAlgorithm& lbfgs_trainer();                // train_lbfgs.cpp
const TrainingAlgorithm& newton_trainer();               // train_newton.cpp
const TrainingAlgorithm& l2sgd_trainer();                // train_l2sgd.cpp
const TrainingAlgorithm& averaged_perceptron_trainer();  // train_averaged_perceptron.cpp
const TrainingAlgorithm& passive_aggressive_trainer();   // train_passive_aggressive.cpp
const TrainingAlgorithm& arow_trainer();                 // train_arow.cpp

const std::vector<const TrainingAlgorithm*>& training_algorithms() {
  static const std::vector<const TrainingAlgorithm*> list = {
      &lbfgs_trainer(), &newton_trainer(), &l2sgd_trainer(), &averaged_perceptron_trainer(),
      &passive_aggressive_trainer(), &arow_trainer(),
  };
  return list;
}

const TrainingAlgorithm* find_training_algorithm(std::string_view name) {
  for (const auto* a : training_algorithms()) {
    if (name == a->name()) return a;
    for (const auto& alias : a->aliases())
      if (name == alias) return a;
  }
  return nullptr;
}

std::string training_algorithm_names() {
  std::string out;
  for (const auto* a : training_algorithms()) {
    if (!out.empty()) out += " | ";
    out += a->name();
    for (const auto& alias : a->aliases()) out += " (" + alias + ")";
  }
  return out;
}

}  // namespace explica::crf
