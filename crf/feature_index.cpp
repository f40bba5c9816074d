#include "crf/feature_index.hpp"

#include <algorithm>

namespace explica::crf {

std::int64_t FeatureIndex::state_feature(std::uint32_t attribute, std::uint32_t label) const {
  if (attribute >= attribute_count()) return -1;
  const auto first = feature_label.begin() + attribute_begin[attribute];
  const auto last = feature_label.begin() + attribute_begin[attribute + 1];
  const auto it = std::lower_bound(first, last, label);
  if (it == last || *it != label) return -1;
  return it - feature_label.begin();
}

std::vector<std::uint32_t> disabled_features(const Dataset& data, std::span<const std::uint32_t> sequences,
                                             const FeatureIndex& index, const FeatureOptions& options) {
  std::vector<std::uint32_t> disabled;
  const std::uint32_t L = index.label_count;
  if (!options.all_transitions) {
    std::vector<char> seen(std::size_t{L} * L, 0);
    for (const auto s : sequences)
      for (auto i = data.sequence_begin[s] + 1; i < data.sequence_begin[s + 1]; ++i)
        seen[std::size_t{data.item_labels[i - 1]} * L + data.item_labels[i]] = 1;
    for (std::size_t k = 0; k < seen.size(); ++k)
      if (!seen[k]) disabled.push_back(static_cast<std::uint32_t>(index.transition_offset() + k));
  }
  if (!options.start_end_transitions)
    for (std::size_t k = index.start_offset(); k < index.feature_count(); ++k)
      disabled.push_back(static_cast<std::uint32_t>(k));
  return disabled;
}

FeatureIndex build_feature_index(const Dataset& data, std::span<const std::uint32_t> sequences,
                                 const FeatureOptions& options) {
  FeatureIndex index;
  const auto labels = static_cast<std::uint32_t>(data.labels.size());
  const std::size_t attributes = data.attributes.size();
  index.label_count = labels;
  index.attribute_begin.assign(attributes + 1, 0);
  if (options.all_state_pairs) {
    std::vector<char> used(attributes, 0);
    for (const auto s : sequences)
      for (auto i = data.sequence_begin[s]; i < data.sequence_begin[s + 1]; ++i)
        for (auto k = data.item_begin[i]; k < data.item_begin[i + 1]; ++k) used[data.attribute_ids[k]] = 1;
    for (std::size_t a = 0; a < attributes; ++a) {
      index.attribute_begin[a + 1] = index.attribute_begin[a] + (used[a] ? labels : 0);
      if (used[a])
        for (std::uint32_t y = 0; y < labels; ++y) index.feature_label.push_back(y);
    }
    return index;
  }
  // Pairs seen in training: collect (attribute, label) keys, sort, deduplicate.
  std::vector<std::uint64_t> pairs;
  for (const auto s : sequences)
    for (auto i = data.sequence_begin[s]; i < data.sequence_begin[s + 1]; ++i)
      for (auto k = data.item_begin[i]; k < data.item_begin[i + 1]; ++k)
        pairs.push_back((std::uint64_t{data.attribute_ids[k]} << 32) | data.item_labels[i]);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  index.feature_label.reserve(pairs.size());
  for (const auto key : pairs) {
    ++index.attribute_begin[(key >> 32) + 1];
    index.feature_label.push_back(static_cast<std::uint32_t>(key & 0xffffffffu));
  }
  for (std::size_t a = 0; a < attributes; ++a) index.attribute_begin[a + 1] += index.attribute_begin[a];
  return index;
}

}  // namespace explica::crf
