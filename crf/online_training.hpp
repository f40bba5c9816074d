#pragma once
// What the online trainers (l2sgd, ap, pa, arow: crf/train_*.cpp) share, so that each of their
// files holds only its update rule: the seeded order in which they visit the training
// sequences, one sequence's scores and Viterbi path under the current weights, the features on
// a label path, and the sparse difference F(x, y) - F(x, y') of two paths (CRFsuite's delta_t).
//
// Determinism: the order is a Fisher-Yates shuffle driven by std::mt19937_64 (whose output the
// standard fixes) with `shuffle_seed`, reshuffled every epoch, as CRFsuite's dataset_shuffle reshuffles
// its permutation (with rand(), which differs between C libraries): same data, options and seed,
// same model bytes.  Online training is sequential by nature; `threads` does not apply.
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "crf/chain_inference.hpp"
#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/training_algorithm.hpp"

namespace explica::crf {

// The seed parameter every online trainer declares.
AlgorithmParameter shuffle_seed_parameter();
// `own` followed by max_iterations (default 100 epochs), epsilon (default 0) and seed: the
// parameter list of the perceptron-like trainers (ap, pa, arow), CRFsuite's order.
std::vector<AlgorithmParameter> with_epoch_parameters(std::vector<AlgorithmParameter> own, const char* epsilon_help);
// Refuses max_iterations=0 for an algorithm whose epsilon test may never fire.
void require_epochs(const TrainerOptions& options, const char* algorithm);

class SequenceOrder {
 public:
  SequenceOrder(std::span<const std::uint32_t> sequences, std::uint64_t seed);
  void shuffle();
  std::size_t size() const { return order_.size(); }
  std::uint32_t operator[](std::size_t i) const { return order_[i]; }

 private:
  std::vector<std::uint32_t> order_;
  std::mt19937_64 random_;
};

// One sequence under weights * scale: its state scores (in workspace().scores), transition
// tables, Viterbi path and path scores; and the enabled features on a label path.
class OnlineChain {
 public:
  OnlineChain(const Dataset& data, const FeatureIndex& index, std::span<const char> disabled);
  // exponentials: also the exp tables forward-backward needs (l2sgd), not only Viterbi's.
  void set(std::uint32_t sequence, std::span<const double> weights, double scale = 1.0, bool exponentials = false);
  std::size_t length() const { return length_; }
  std::span<const std::uint32_t> reference() const;  // the sequence's labels
  // Viterbi labels into `path`; returns their score.
  double viterbi(std::vector<std::uint32_t>& path);
  // Score of a label path (state scores, transitions, START and END).
  double path_score(std::span<const std::uint32_t> path) const;
  // Labels that differ between the reference and `path`.
  std::size_t differences(std::span<const std::uint32_t> path) const;
  // Calls add(feature, value) for each enabled feature on `path`, in item order (the item's
  // state features in attribute order, then the transition into it; START first, END last).
  template <class Add>
  void for_each_feature(std::span<const std::uint32_t> path, Add&& add) const;

  Workspace& workspace() { return ws_; }
  const TransitionTables& tables() const { return tables_; }
  const SequenceView& view() const { return view_; }
  std::span<const char> disabled() const { return disabled_; }
  const FeatureIndex& index() const { return index_; }

 private:
  const Dataset& data_;
  const FeatureIndex& index_;
  std::span<const char> disabled_;
  std::uint32_t sequence_ = 0;
  std::size_t length_ = 0;
  Workspace ws_;
  SequenceView view_;
  TransitionTables tables_;
};

// delta = weight * (F(x, reference) - F(x, predicted)) over the enabled features, each feature
// once (CRFsuite's delta_collect and delta_finalize).
class FeatureDifference {
 public:
  explicit FeatureDifference(std::size_t features) : delta_(features, 0.0), used_(features, 0) {}
  void set(const OnlineChain& chain, std::span<const std::uint32_t> reference, std::span<const std::uint32_t> predicted,
           double weight = 1.0);
  const std::vector<std::uint32_t>& features() const { return features_; }
  double operator[](std::uint32_t feature) const { return delta_[feature]; }
  double squared_norm() const;

 private:
  std::vector<double> delta_;
  std::vector<char> used_;
  std::vector<std::uint32_t> features_;
};

// CRFsuite's averaging trick (ap, and pa with averaging): the weights w and ws, the sum of
// step * every update, so that the average of w over every step so far is w - ws / step without
// a pass over w per step.  add() computes w += scale * value, ws += (scale * step) * value: the
// same operations, in the same order, as the trainers wrote by hand before, so models keep
// their bytes.
class AveragedWeights {
 public:
  explicit AveragedWeights(std::vector<double>& w) : w_(w), ws_(w.size(), 0.0), average_(w) {}
  void add(std::uint32_t feature, double scale, double value) {
    w_[feature] += scale * value;
    ws_[feature] += scale * step_ * value;
  }
  void next_step() { ++step_; }
  // The average (or, with `averaged` false, w itself), in a vector owned by this object.
  const std::vector<double>& result(bool averaged = true) {
    for (std::size_t k = 0; k < w_.size(); ++k) average_[k] = averaged ? w_[k] - ws_[k] / step_ : w_[k];
    return average_;
  }
  // Moves the last result() into the trainer's weights (the model returned).
  void finish() { w_ = std::move(average_); }

 private:
  std::vector<double>& w_;
  std::vector<double> ws_, average_;
  double step_ = 1;
};

// The epoch loop of the perceptron-like trainers (ap, pa, arow), as CRFsuite's: each epoch
// shuffles the order, calls visit(sequence) for every sequence (it returns the sequence's loss),
// then reports result() (the model so far) and stops when loss / sequences < epsilon (<= when
// `inclusive`, AROW's test), after max_iterations epochs, or when the callback asks.
template <class Visit, class Result>
TrainingOutcome run_epochs(const TrainingProblem& problem, SequenceOrder& order, bool inclusive, Visit&& visit,
                           Result&& result) {
  const int epochs = problem.max_iterations();
  const double epsilon = problem.epsilon();
  TrainingOutcome out;
  std::uint64_t seen = 0;
  for (int epoch = 1; epoch <= epochs; ++epoch) {
    order.shuffle();
    double loss = 0;
    for (std::size_t n = 0; n < order.size(); ++n, ++seen) loss += visit(order[n]);
    out.iterations = epoch;
    out.objective = loss;
    TrainingProgress p;
    p.iteration = epoch;
    p.objective = loss;
    p.improvement = std::numeric_limits<double>::quiet_NaN();
    p.updates = seen;
    if (!problem.report(p, result())) {
      out.stop_reason = "callback";
      return out;
    }
    const double mean = loss / static_cast<double>(order.size());
    if (inclusive ? mean <= epsilon : mean < epsilon) {
      out.stop_reason = "epsilon";
      return out;
    }
  }
  out.stop_reason = "max_iterations";
  return out;
}

template <class Add>
void OnlineChain::for_each_feature(std::span<const std::uint32_t> path, Add&& add) const {
  const std::uint32_t L = index_.label_count;
  const std::size_t attributes = index_.attribute_count();
  const std::uint64_t origin = view_.item_begin.front();
  const auto emit = [&](std::size_t f, double v) {
    if (!disabled_[f]) add(static_cast<std::uint32_t>(f), v);
  };
  if (length_ > 0) emit(index_.start_offset() + path[0], 1.0);
  for (std::size_t t = 0; t < length_; ++t) {
    for (auto k = view_.item_begin[t] - origin; k < view_.item_begin[t + 1] - origin; ++k) {
      const std::uint32_t a = view_.attribute_ids[k];
      if (a >= attributes) continue;
      const auto f = index_.state_feature(a, path[t]);
      if (f >= 0) emit(static_cast<std::size_t>(f), view_.values ? view_.values[k] : 1.0);
    }
    if (t > 0) emit(index_.transition_offset() + std::size_t{path[t - 1]} * L + path[t], 1.0);
  }
  if (length_ > 0) emit(index_.end_offset() + path[length_ - 1], 1.0);
}

}  // namespace explica::crf
