// Passive-aggressive training (Crammer et al. 2006), CRFsuite's train_passive_aggressive.c
// behind the trainer interface: every epoch visits the sequences in a seeded shuffled order;
// where the Viterbi path y' differs from the reference y, the weights move along
// delta = F(x, y) - F(x, y') by tau, with the cost
//   cost = score(y') - score(y) + sqrt(wrong labels)   (error_sensitive = 1; else + 1)
// and tau = cost / ||delta||^2 (type 0, PA), min(c, cost / ||delta||^2) (1, PA-I) or
// cost / (||delta||^2 + 1 / (2c)) (2, PA-II).  averaging = 1 returns the average of the weights
// after every sequence (w - ws / u, as CRFsuite keeps it).  Loss: the epoch's summed cost; stops
// when loss / sequences < epsilon (default 0: never) or after max_iterations epochs (100).
// A difference of norm 0 (the two paths share every enabled feature) moves nothing.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "crf/online_training.hpp"

namespace explica::crf {
namespace {

class PassiveAggressiveTrainer final : public TrainingAlgorithm {
 public:
  const char* name() const override { return Algorithm::passive_aggressive; }
  std::vector<std::string> aliases() const override { return {"passive-aggressive"}; }
  const char* description() const override { return "passive-aggressive (PA, PA-I, PA-II)"; }
  const std::vector<AlgorithmParameter>& parameters() const override {
    static const std::vector<AlgorithmParameter> list = with_epoch_parameters({
        {"type",
         "The strategy for updating feature weights: {\n"
         "    0: PA without slack variables,\n"
         "    1: PA type I,\n"
         "    2: PA type II\n"
         "}.\n",
         1, true, {"type", true, 0, 2}},
        {"c", "The aggressiveness parameter.", 1, true, {"c", false, 0, std::numeric_limits<double>::max(), true}},
        {"error_sensitive", "Consider the number of incorrect labels to the cost function.", 1, true,
         {"error_sensitive", true, 0, 1}},
        {"averaging", "Compute the average of feature weights (similarly to Averaged Perceptron).", 1, true,
         {"averaging", true, 0, 1}},
    }, "The stopping criterion (the mean loss).");
    return list;
  }
  void validate(const TrainerOptions& o) const override { require_epochs(o, name()); }

  TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& w) const override {
    const std::size_t K = w.size();
    const std::vector<char> disabled = problem.disabled_mask();
    OnlineChain chain(problem.data, problem.index, disabled);
    SequenceOrder order(problem.sequences, static_cast<std::uint64_t>(problem.option("shuffle_seed")));
    FeatureDifference delta(K);
    const int type = static_cast<int>(problem.option("type"));
    const double c = problem.option("c");
    const bool error_sensitive = problem.option("error_sensitive") != 0;
    const bool averaging = problem.option("averaging") != 0;
    const auto tau_of = [&](double cost, double norm2) {
      if (type == 1) return std::min(c, cost / norm2);
      if (type == 2) return cost / (norm2 + 0.5 / c);
      return cost / norm2;
    };
    AveragedWeights weights(w);
    std::vector<std::uint32_t> path;
    const auto visit = [&](std::uint32_t s) {
      chain.set(s, w);
      const double predicted_score = chain.viterbi(path);
      const std::size_t d = chain.differences(path);
      double cost = 0;
      if (d > 0) {
        const double error = predicted_score - chain.path_score(chain.reference());
        cost = error + (error_sensitive ? std::sqrt(static_cast<double>(d)) : 1.0);
        delta.set(chain, chain.reference(), path);
        const double norm2 = delta.squared_norm();
        if (norm2 > 0) {
          const double tau = tau_of(cost, norm2);
          for (const auto f : delta.features()) weights.add(f, tau, delta[f]);
        }
      }
      weights.next_step();
      return cost;
    };
    TrainingOutcome out = run_epochs(problem, order, false, visit,
                                     [&]() -> const std::vector<double>& { return weights.result(averaging); });
    weights.finish();
    return out;
  }
};

}  // namespace

const TrainingAlgorithm& passive_aggressive_trainer() {
  static const PassiveAggressiveTrainer trainer;
  return trainer;
}

}  // namespace explica::crf
