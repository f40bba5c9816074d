// Stochastic gradient descent on the L2-regularised objective NLL + c2 ||w||^2 (the objective of
// lbfgs), CRFsuite's train_l2sgd.c behind the trainer interface: Pegasos-style steps
// eta = 1 / (lambda (t0 + t)), lambda = 2 c2 / N, one sequence at a time, the weight decay
// (1 - eta lambda) kept as a scale factor so that a step touches only the sequence's features,
// the scale folded into the weights after every epoch.  t0 comes from CRFsuite's calibration:
// on calibration.samples sequences (the first of a shuffled order), one epoch from the starting
// weights per candidate eta, starting at calibration.eta and multiplied by calibration.rate
// while the loss goes down (calibration.candidates good ones), then divided; the eta with the
// lowest loss wins (at most calibration.max_trials trials).  Training stops when the loss
// improved by less than delta (1e-6) over `period` epochs, or after max_iterations (1000); the
// epoch with the lowest loss gives the model, as in CRFsuite.
#include <algorithm>
#include <cmath>
#include <fmt/core.h>
#include <limits>

#include "crf/online_training.hpp"

namespace explica::crf {
namespace {

constexpr double kAny = std::numeric_limits<double>::max();

// One sequence's loss -log p(y|x) under w * decay, and the step w += gain (observed - expected).
class SgdStep {
 public:
  SgdStep(const TrainingProblem& problem, std::span<const char> disabled)
      : chain_(problem.data, problem.index, disabled),
        index_(problem.index),
        pair_sums_(std::size_t{problem.index.label_count} * problem.index.label_count) {}

  double loss_only(std::uint32_t s, std::span<const double> w) {
    chain_.set(s, w, 1.0, true);
    if (chain_.length() == 0) return 0;
    return log_partition(chain_.tables(), chain_.length(), chain_.workspace()) - chain_.path_score(chain_.reference());
  }

  double step(std::uint32_t s, std::vector<double>& w, double decay, double gain) {
    chain_.set(s, w, decay, true);
    const std::size_t T = chain_.length();
    if (T == 0) return 0;
    const std::uint32_t L = index_.label_count;
    std::fill(pair_sums_.begin(), pair_sums_.end(), 0.0);
    Workspace& ws = chain_.workspace();
    const double log_z = forward_backward(chain_.tables(), T, ws, pair_sums_);
    const double loss = log_z - chain_.path_score(chain_.reference());
    const std::span<const char> disabled = chain_.disabled();
    chain_.for_each_feature(chain_.reference(), [&](std::uint32_t f, double v) { w[f] += gain * v; });
    const SequenceView& view = chain_.view();
    const std::uint64_t origin = view.item_begin.front();
    const std::uint32_t* begin = index_.attribute_begin.data();
    const std::uint32_t* label = index_.feature_label.data();
    for (std::size_t t = 0; t < T; ++t) {
      const double* p = ws.marginals.data() + t * L;
      for (auto k = view.item_begin[t] - origin; k < view.item_begin[t + 1] - origin; ++k) {
        const std::uint32_t a = view.attribute_ids[k];
        if (a >= index_.attribute_count()) continue;
        const double g = gain * (view.values ? view.values[k] : 1.0);
        for (std::uint32_t f = begin[a]; f < begin[a + 1]; ++f)
          if (!disabled[f]) w[f] -= g * p[label[f]];
      }
    }
    const TransitionTables& tables = chain_.tables();
    for (std::size_t k = 0; k < std::size_t{L} * L; ++k) {
      const std::size_t f = index_.transition_offset() + k;
      if (!disabled[f]) w[f] -= gain * pair_sums_[k] * tables.transition[k];
    }
    for (std::uint32_t j = 0; j < L; ++j) {
      if (!disabled[index_.start_offset() + j]) w[index_.start_offset() + j] -= gain * ws.marginals[j];
      if (!disabled[index_.end_offset() + j]) w[index_.end_offset() + j] -= gain * ws.marginals[(T - 1) * L + j];
    }
    return loss;
  }

 private:
  OnlineChain chain_;
  const FeatureIndex& index_;
  std::vector<double> pair_sums_;
};

double squared_norm(std::span<const double> w) {
  double n = 0;
  for (const double x : w) n += x * x;
  return n;
}

class L2SgdTrainer final : public TrainingAlgorithm {
 public:
  const char* name() const override { return Algorithm::l2sgd; }
  const char* description() const override { return "stochastic gradient descent with L2 regularization"; }
  const std::vector<AlgorithmParameter>& parameters() const override {
    static const std::vector<AlgorithmParameter> list = {
        {"c2", "Coefficient for L2 regularization."},
        {"max_iterations", "The maximum number of iterations (epochs) for SGD optimization.", 1000},
        {"period", "The duration of iterations to test the stopping criterion."},
        {"delta", "The threshold for the stopping criterion; an optimization process stops when\n"
                  "the improvement of the log likelihood over the last ${period} iterations is no\n"
                  "greater than this threshold.", 1e-6},
        {"calibration.eta", "The initial value of learning rate (eta) used for calibration.", 0.1, true,
         {"calibration.eta", false, 0, kAny, true}},
        {"calibration.rate", "The rate of increase/decrease of learning rate for calibration.", 2, true,
         {"calibration.rate", false, 1, kAny, true}},
        {"calibration.samples", "The number of instances used for calibration.", 1000, true,
         {"calibration.samples", true, 1, 2147483647.0}},
        {"calibration.candidates", "The number of candidates of learning rate.", 10, true,
         {"calibration.candidates", true, 1, 1000}},
        {"calibration.max_trials", "The maximum number of trials of learning rates for calibration.", 20, true,
         {"calibration.max_trials", true, 1, 1000}},
        shuffle_seed_parameter(),
    };
    return list;
  }
  void validate(const TrainerOptions& o) const override {
    if (!(o.c2 > 0)) throw std::invalid_argument("algorithm l2sgd needs c2 > 0 (its step size is 1 / (2 c2 / N) t)");
  }

  TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& w) const override {
    const std::vector<char> disabled = problem.disabled_mask();
    SgdStep sgd(problem, disabled);
    SequenceOrder order(problem.sequences, static_cast<std::uint64_t>(problem.option("shuffle_seed")));
    const double N = static_cast<double>(order.size());
    const double lambda = 2.0 * problem.options.c2 / std::max(1.0, N);
    const std::vector<double> start = w;
    const double t0 = calibrate(problem, sgd, order, start, lambda);
    TrainingOutcome out = descend(problem, sgd, order, w, t0, lambda);
    out.values.push_back({"t0", fmt::format("{:.17g}", t0)});
    return out;
  }

 private:
  // One epoch over order[0, count) from w: the summed loss, plus the L2 term (lambda/2) |w|^2
  // count of the weights at the end (CRFsuite's).  t counts the steps across epochs.
  static double epoch(SgdStep& sgd, const SequenceOrder& order, std::size_t count, std::vector<double>& w, double t0,
                      double lambda, double& t, double& eta) {
    double decay = 1, loss = 0;
    for (std::size_t i = 0; i < count; ++i) {
      eta = 1.0 / (lambda * (t0 + t));
      decay *= 1.0 - eta * lambda;
      loss += sgd.step(order[i], w, decay, eta / decay);
      ++t;
    }
    for (double& x : w) x *= decay;
    return loss + 0.5 * lambda * squared_norm(w) * static_cast<double>(count);
  }

  static double calibrate(const TrainingProblem& problem, SgdStep& sgd, SequenceOrder& order,
                          const std::vector<double>& start, double lambda) {
    const double initial_eta = problem.option("calibration.eta");
    const double rate = problem.option("calibration.rate");
    const int candidates = static_cast<int>(problem.option("calibration.candidates"));
    const int max_trials = static_cast<int>(problem.option("calibration.max_trials"));
    const std::size_t S = std::min(order.size(), static_cast<std::size_t>(problem.option("calibration.samples")));
    order.shuffle();
    double initial_loss = 0;
    for (std::size_t i = 0; i < S; ++i) initial_loss += sgd.loss_only(order[i], start);
    initial_loss += 0.5 * lambda * squared_norm(start) * static_cast<double>(S);
    double eta = initial_eta, best_eta = initial_eta, best_loss = std::numeric_limits<double>::max();
    int left = candidates, trials = 1;
    bool decreasing = false;
    std::vector<double> w;
    while (left > 0 || !decreasing) {
      w = start;
      double t = 0, last_eta = 0;
      const double loss = epoch(sgd, order, S, w, 1.0 / (lambda * eta), lambda, t, last_eta);
      const bool ok = std::isfinite(loss) && loss < initial_loss;
      if (ok) --left;
      if (std::isfinite(loss) && loss < best_loss) {
        best_loss = loss;
        best_eta = eta;
      }
      if (!decreasing) {
        if (ok && left > 0) {
          eta *= rate;
        } else {
          decreasing = true;
          left = candidates;
          eta = initial_eta / rate;
        }
      } else {
        eta /= rate;
      }
      if (max_trials <= ++trials) break;
    }
    return 1.0 / (lambda * best_eta);
  }

  static TrainingOutcome descend(const TrainingProblem& problem, SgdStep& sgd, SequenceOrder& order,
                                 std::vector<double>& w, double t0, double lambda) {
    const int max_epochs = problem.max_iterations();
    const int period = problem.options.period;
    const double delta = problem.delta();
    std::vector<double> window(static_cast<std::size_t>(period), 0.0), best_w = w;
    double best_loss = std::numeric_limits<double>::max(), t = 0, eta = 0;
    TrainingOutcome out;
    for (int k = 1; max_epochs == 0 || k <= max_epochs; ++k) {
      order.shuffle();
      const double loss = epoch(sgd, order, order.size(), w, t0, lambda, t, eta);
      out.iterations = k;
      if (!std::isfinite(loss)) {
        out.objective = loss;
        out.stop_reason = "overflow";
        return out;  // crf::train refuses the non-finite objective
      }
      if (loss < best_loss) {
        best_loss = loss;
        best_w = w;
      }
      double improvement = std::numeric_limits<double>::quiet_NaN();
      if (period < k) improvement = (window[static_cast<std::size_t>((k - 1) % period)] - loss) / loss;
      window[static_cast<std::size_t>((k - 1) % period)] = loss;
      TrainingProgress p;
      p.iteration = k;
      p.objective = loss;
      p.improvement = improvement;
      p.learning_rate = eta;
      p.updates = static_cast<std::uint64_t>(t);
      if (!problem.report(p, w)) {
        out.stop_reason = "callback";
        break;
      }
      if (period < k && improvement < delta) {
        out.stop_reason = "delta";
        break;
      }
    }
    if (out.stop_reason.empty()) out.stop_reason = "max_iterations";
    w = std::move(best_w);
    out.objective = best_loss;
    return out;
  }
};

}  // namespace

const TrainingAlgorithm& l2sgd_trainer() {
  static const L2SgdTrainer trainer;
  return trainer;
}

}  // namespace explica::crf
