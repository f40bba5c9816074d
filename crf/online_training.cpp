#include "crf/online_training.hpp"

#include <stdexcept>
#include <string>

namespace explica::crf {

AlgorithmParameter shuffle_seed_parameter() {
  return {"shuffle_seed", "The seed of the order in which every epoch visits the sequences (explica's; CRFsuite uses rand()).",
          0, true, {"shuffle_seed", true, 0, 4294967295.0}, false};
}

std::vector<AlgorithmParameter> with_epoch_parameters(std::vector<AlgorithmParameter> own, const char* epsilon_help) {
  own.push_back({"max_iterations", "The maximum number of iterations.", 100});
  own.push_back({"epsilon", epsilon_help, 0});
  own.push_back(shuffle_seed_parameter());
  return own;
}

void require_epochs(const TrainerOptions& options, const char* algorithm) {
  if (options.max_iterations && *options.max_iterations == 0)
    throw std::invalid_argument(std::string("algorithm ") + algorithm +
                                ": max_iterations must be at least 1 (its epochs; its epsilon test may never stop it)");
}

SequenceOrder::SequenceOrder(std::span<const std::uint32_t> sequences, std::uint64_t seed)
    : order_(sequences.begin(), sequences.end()), random_(seed) {}

void SequenceOrder::shuffle() {
  for (std::size_t i = order_.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(random_() % i);
    std::swap(order_[i - 1], order_[j]);
  }
}

OnlineChain::OnlineChain(const Dataset& data, const FeatureIndex& index, std::span<const char> disabled)
    : data_(data), index_(index), disabled_(disabled) {}

void OnlineChain::set(std::uint32_t sequence, std::span<const double> weights, double scale, bool exponentials) {
  sequence_ = sequence;
  length_ = data_.sequence_length(sequence);
  const std::uint32_t L = index_.label_count;
  ws_.reserve(length_, L);
  view_ = sequence_view(data_, sequence, ws_.attribute_ids);
  compute_state_scores(index_, weights, view_, ws_.scores);
  if (scale != 1.0)
    for (std::size_t k = 0; k < length_ * L; ++k) ws_.scores[k] *= scale;
  update_transition_tables(tables_, index_, weights, scale, exponentials);
}

std::span<const std::uint32_t> OnlineChain::reference() const {
  return {data_.item_labels.data() + data_.sequence_begin[sequence_], length_};
}

double OnlineChain::viterbi(std::vector<std::uint32_t>& path) {
  path.resize(length_);
  if (length_ == 0) return 0;
  return crf::viterbi(tables_, length_, ws_, path);
}

double OnlineChain::path_score(std::span<const std::uint32_t> path) const {
  if (length_ == 0) return 0;
  const std::uint32_t L = index_.label_count;
  double s = tables_.log_start[path[0]] + ws_.scores[path[0]];
  for (std::size_t t = 1; t < length_; ++t)
    s += tables_.log_transition[std::size_t{path[t - 1]} * L + path[t]] + ws_.scores[t * L + path[t]];
  return s + tables_.log_end[path[length_ - 1]];
}

std::size_t OnlineChain::differences(std::span<const std::uint32_t> path) const {
  const auto ref = reference();
  std::size_t d = 0;
  for (std::size_t t = 0; t < length_; ++t) d += ref[t] != path[t];
  return d;
}

void FeatureDifference::set(const OnlineChain& chain, std::span<const std::uint32_t> reference,
                            std::span<const std::uint32_t> predicted, double weight) {
  for (const auto f : features_) {
    delta_[f] = 0;
    used_[f] = 0;
  }
  features_.clear();
  const auto collect = [&](double sign) {
    return [this, sign, weight](std::uint32_t f, double v) {
      if (!used_[f]) {
        used_[f] = 1;
        features_.push_back(f);
      }
      delta_[f] += sign * weight * v;
    };
  };
  chain.for_each_feature(reference, collect(1.0));
  chain.for_each_feature(predicted, collect(-1.0));
}

double FeatureDifference::squared_norm() const {
  double n = 0;
  for (const auto f : features_) n += delta_[f] * delta_[f];
  return n;
}

}  // namespace explica::crf
