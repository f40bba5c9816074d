#pragma once
// The CRF's features and the layout of its weight vector.
//
//   [0, S)                      state features (attribute a, label y), grouped by attribute:
//                               a's features are [attribute_begin[a], attribute_begin[a+1]) and
//                               feature p scores label feature_label[p]
//   S + i*L + j                 transition label i -> label j
//   S + L*L + j                 START -> j   (first item has label j)
//   S + L*L + L + i             i -> END     (last item has label i)
//
// Feature id = position in the weight vector, so scoring an item touches exactly the weights of
// its attributes' features in memory order (the sparse kernel of crf/chain_inference.hpp).
#include <cstdint>
#include <span>
#include <vector>

#include "crf/dataset.hpp"

namespace explica::crf {

struct FeatureOptions {
  // CRFsuite's feature.possible_states: every (attribute, label) pair rather than only the pairs
  // seen in the training data (its default, and ours).
  bool all_state_pairs = false;
  // START -> label and label -> END transition features (CRFsuite has none).
  bool start_end_transitions = true;
  // Every label -> label transition; false: only transitions seen in training, CRFsuite's
  // default (feature.possible_transitions=0).
  bool all_transitions = true;
  // CRFsuite's feature.minfreq: state features whose summed attribute values, and transitions
  // whose counts, in the training sequences are below it are held at 0 (0: none is).
  double min_frequency = 0;
};

struct FeatureIndex {
  std::uint32_t label_count = 0;
  std::vector<std::uint32_t> attribute_begin{0};  // size attributes + 1
  std::vector<std::uint32_t> feature_label;       // size S

  std::size_t attribute_count() const { return attribute_begin.size() - 1; }
  std::size_t state_count() const { return feature_label.size(); }
  std::size_t transition_offset() const { return state_count(); }
  std::size_t start_offset() const { return state_count() + std::size_t{label_count} * label_count; }
  std::size_t end_offset() const { return start_offset() + label_count; }
  std::size_t feature_count() const { return end_offset() + label_count; }
  // The state feature of (attribute, label), or -1 when there is none.
  std::int64_t state_feature(std::uint32_t attribute, std::uint32_t label) const;
};

// Weight ids that `options` switch off (unseen transitions, START/END, features rarer than
// min_frequency): training keeps them at 0, so they exist in the layout but contribute nothing.
// Ascending.
std::vector<std::uint32_t> disabled_features(const Dataset& data, std::span<const std::uint32_t> sequences,
                                             const FeatureIndex& index, const FeatureOptions& options);

// Features over the attributes and labels of `data`, from the items of `sequences` only (the
// training part when cross-validating).  Deterministic: same data, same index.
FeatureIndex build_feature_index(const Dataset& data, std::span<const std::uint32_t> sequences,
                                 const FeatureOptions& options);

}  // namespace explica::crf
