// The averaged perceptron (Collins 2002), CRFsuite's train_averaged_perceptron.c behind the
// trainer interface: every epoch visits the sequences in a seeded shuffled order, tags each with
// the current weights and, where the Viterbi path differs from the reference, adds the
// reference path's features and subtracts the predicted path's.  The model is the average of
// the weights after every sequence, kept as CRFsuite keeps it: w and ws = sum of c * update,
// average = w - ws / c.  Loss: the epoch's sum over sequences of wrong labels / length; stops
// when loss / sequences < epsilon (default 0: never) or after max_iterations epochs (100).
#include <cmath>
#include <stdexcept>

#include "crf/online_training.hpp"

namespace explica::crf {
namespace {

class AveragedPerceptronTrainer final : public TrainingAlgorithm {
 public:
  const char* name() const override { return Algorithm::averaged_perceptron; }
  std::vector<std::string> aliases() const override { return {"averaged-perceptron"}; }
  const char* description() const override { return "averaged perceptron"; }
  const std::vector<AlgorithmParameter>& parameters() const override {
    static const std::vector<AlgorithmParameter> list =
        with_epoch_parameters({}, "The stopping criterion (the ratio of incorrect label predictions).");
    return list;
  }
  void validate(const TrainerOptions& o) const override { require_epochs(o, name()); }

  TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& w) const override {
    const std::vector<char> disabled = problem.disabled_mask();
    OnlineChain chain(problem.data, problem.index, disabled);
    SequenceOrder order(problem.sequences, static_cast<std::uint64_t>(problem.option("shuffle_seed")));
    AveragedWeights weights(w);
    std::vector<std::uint32_t> path;
    const auto visit = [&](std::uint32_t s) {
      chain.set(s, w);
      chain.viterbi(path);
      const std::size_t d = chain.differences(path);
      double loss = 0;
      if (d > 0) {
        chain.for_each_feature(chain.reference(), [&](std::uint32_t f, double v) { weights.add(f, 1.0, v); });
        chain.for_each_feature(path, [&](std::uint32_t f, double v) { weights.add(f, -1.0, v); });
        loss = static_cast<double>(d) / static_cast<double>(chain.length());
      }
      weights.next_step();
      return loss;
    };
    TrainingOutcome out =
        run_epochs(problem, order, false, visit, [&]() -> const std::vector<double>& { return weights.result(); });
    weights.finish();
    return out;
  }
};

}  // namespace

const TrainingAlgorithm& averaged_perceptron_trainer() {
  static const AveragedPerceptronTrainer trainer;
  return trainer;
}

}  // namespace explica::crf
