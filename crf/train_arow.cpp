// AROW, adaptive regularisation of weight vectors (Crammer, Kulesza & Dredze 2009), CRFsuite's
// train_arow.c behind the trainer interface: a Gaussian over the weights, its mean the model and
// a diagonal covariance starting at `variance`.  Every epoch visits the sequences in a seeded
// shuffled order; where the Viterbi path y' (under the mean) differs from the reference y, with
// delta = F(x, y) - F(x, y') and cost = score(y') - score(y) + wrong labels:
//   alpha = cost / (gamma + sum_k delta_k^2 cov_k),  mean_k += alpha cov_k delta_k,
//   cov_k = 1 / (1 / cov_k + delta_k^2 / gamma).
// Loss: the epoch's summed cost; stops when loss / sequences <= epsilon (default 0: an epoch
// without a mistake) or after max_iterations epochs (100).
#include <cmath>
#include <stdexcept>
#include <limits>

#include "crf/online_training.hpp"

namespace explica::crf {
namespace {

class ArowTrainer final : public TrainingAlgorithm {
 public:
  const char* name() const override { return Algorithm::arow; }
  const char* description() const override { return "adaptive regularization of weight vectors (AROW)"; }
  const std::vector<AlgorithmParameter>& parameters() const override {
    constexpr double any = std::numeric_limits<double>::max();
    static const std::vector<AlgorithmParameter> list = with_epoch_parameters({
        {"variance", "The initial variance of every feature weight.", 1, true, {"variance", false, 0, any, true}},
        {"gamma", "Tradeoff parameter.", 1, true, {"gamma", false, 0, any, true}},
    }, "The stopping criterion (the mean loss).");
    return list;
  }
  void validate(const TrainerOptions& o) const override { require_epochs(o, name()); }

  TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& mean) const override {
    const std::size_t K = mean.size();
    const std::vector<char> disabled = problem.disabled_mask();
    OnlineChain chain(problem.data, problem.index, disabled);
    SequenceOrder order(problem.sequences, static_cast<std::uint64_t>(problem.option("shuffle_seed")));
    FeatureDifference delta(K);
    const double gamma = problem.option("gamma");
    std::vector<double> cov(K, problem.option("variance"));
    std::vector<std::uint32_t> path;
    const auto visit = [&](std::uint32_t s) {
      chain.set(s, mean);
      const double predicted_score = chain.viterbi(path);
      const std::size_t d = chain.differences(path);
      if (d == 0) return 0.0;
      const double cost = predicted_score - chain.path_score(chain.reference()) + static_cast<double>(d);
      delta.set(chain, chain.reference(), path);
      double frac = gamma;
      for (const auto f : delta.features()) frac += delta[f] * delta[f] * cov[f];
      const double alpha = cost / frac;
      for (const auto f : delta.features()) {
        const double prod = delta[f] * delta[f];
        mean[f] += alpha * cov[f] * delta[f];
        cov[f] = 1.0 / (1.0 / cov[f] + prod / gamma);
      }
      return cost;
    };
    return run_epochs(problem, order, true, visit, [&]() -> const std::vector<double>& { return mean; });
  }
};

}  // namespace

const TrainingAlgorithm& arow_trainer() {
  static const ArowTrainer trainer;
  return trainer;
}

}  // namespace explica::crf
