#include "crf/feature_index.hpp"

#include <algorithm>
#include <iterator>

namespace explica::crf {

std::int64_t FeatureIndex::state_feature(std::uint32_t attribute, std::uint32_t label) const {
  if (attribute >= attribute_count()) return -1;
  const auto first = feature_label.begin() + attribute_begin[attribute];
  const auto last = feature_label.begin() + attribute_begin[attribute + 1];
  const auto it = std::lower_bound(first, last, label);
  if (it == last || *it != label) return -1;
  return it - feature_label.begin();
}

namespace {

// Adds the features whose frequency in `sequences` is below min_frequency (CRFsuite's
// featureset_generate keeps those with minfreq <= freq: a state feature's freq sums its
// attribute's values, a transition's counts its occurrences) and keeps `disabled` ascending.
void add_rare_features(const Dataset& data, std::span<const std::uint32_t> sequences, const FeatureIndex& index,
                       double min_frequency, std::vector<std::uint32_t>& disabled) {
  const std::uint32_t L = index.label_count;
  std::vector<double> frequency(index.feature_count(), 0.0);
  std::vector<std::uint32_t> ids;
  for (const auto s : sequences) {
    data.decode_attributes(s, ids);
    const double* values = data.sequence_value_data(s);
    const std::uint64_t origin = data.item_begin[data.sequence_begin[s]];
    for (auto i = data.sequence_begin[s]; i < data.sequence_begin[s + 1]; ++i) {
      const std::uint32_t y = data.item_labels[i];
      for (auto k = data.item_begin[i]; k < data.item_begin[i + 1]; ++k) {
        const auto f = index.state_feature(ids[k - origin], y);
        if (f >= 0) frequency[static_cast<std::size_t>(f)] += values ? values[k - origin] : 1.0;
      }
      if (i > data.sequence_begin[s])
        frequency[index.transition_offset() + std::size_t{data.item_labels[i - 1]} * L + y] += 1;
    }
    if (data.sequence_length(s) > 0) {
      frequency[index.start_offset() + data.item_labels[data.sequence_begin[s]]] += 1;
      frequency[index.end_offset() + data.item_labels[data.sequence_begin[s + 1] - 1]] += 1;
    }
  }
  std::vector<char> mask(index.feature_count(), 0);
  for (const auto f : disabled) mask[f] = 1;
  for (std::size_t f = 0; f < frequency.size(); ++f)
    if (frequency[f] < min_frequency) mask[f] = 1;
  disabled.clear();
  for (std::size_t f = 0; f < mask.size(); ++f)
    if (mask[f]) disabled.push_back(static_cast<std::uint32_t>(f));
}

}  // namespace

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
  if (options.min_frequency > 0) add_rare_features(data, sequences, index, options.min_frequency, disabled);
  return disabled;
}

FeatureIndex build_feature_index(const Dataset& data, std::span<const std::uint32_t> sequences,
                                 const FeatureOptions& options) {
  FeatureIndex index;
  const auto labels = static_cast<std::uint32_t>(data.labels.size());
  const std::size_t attributes = data.attributes.size();
  index.label_count = labels;
  index.attribute_begin.assign(attributes + 1, 0);
  std::vector<std::uint32_t> ids;
  if (options.all_state_pairs) {
    std::vector<char> used(attributes, 0);
    for (const auto s : sequences) {
      data.decode_attributes(s, ids);
      for (const auto a : ids) used[a] = 1;
    }
    for (std::size_t a = 0; a < attributes; ++a) {
      index.attribute_begin[a + 1] = index.attribute_begin[a] + (used[a] ? labels : 0);
      if (used[a])
        for (std::uint32_t y = 0; y < labels; ++y) index.feature_label.push_back(y);
    }
    return index;
  }
  // Pairs seen in training, in (attribute, label) order.  When the attribute x label table is
  // small enough (up to 2^27 bits, 16 MB; CoNLL-2000's is 1 MB, the rover corpora's 1 kB), a bit
  // per pair: one pass, no sort (the sort below was a serial half second of a 15,000-sample
  // training, which a second thread cannot share).
  if (attributes * labels <= (std::size_t{1} << 27)) {
    std::vector<std::uint64_t> seen((attributes * labels + 63) / 64, 0);
    for (const auto s : sequences) {
      data.decode_attributes(s, ids);
      const std::uint64_t origin = data.item_begin[data.sequence_begin[s]];
      for (auto i = data.sequence_begin[s]; i < data.sequence_begin[s + 1]; ++i) {
        const std::size_t y = data.item_labels[i];
        for (auto k = data.item_begin[i]; k < data.item_begin[i + 1]; ++k) {
          const std::size_t bit = std::size_t{ids[k - origin]} * labels + y;
          seen[bit / 64] |= std::uint64_t{1} << (bit % 64);
        }
      }
    }
    for (std::size_t a = 0; a < attributes; ++a) {
      for (std::uint32_t y = 0; y < labels; ++y) {
        const std::size_t bit = a * labels + y;
        if (seen[bit / 64] >> (bit % 64) & 1) index.feature_label.push_back(y);
      }
      index.attribute_begin[a + 1] = static_cast<std::uint32_t>(index.feature_label.size());
    }
    return index;
  }
  // Else the sorted set of (attribute, label) keys.  Collected a batch at a
  // time and merged into the set, so memory follows the distinct pairs, not the occurrences (a
  // key per occurrence was 8 bytes each, 1.2 GB at 150,000 plan sequences).
  std::vector<std::uint64_t> pairs, batch, merged;
  constexpr std::size_t kBatch = std::size_t{1} << 20;
  const auto merge_batch = [&] {
    std::sort(batch.begin(), batch.end());
    batch.erase(std::unique(batch.begin(), batch.end()), batch.end());
    merged.clear();
    std::set_union(pairs.begin(), pairs.end(), batch.begin(), batch.end(), std::back_inserter(merged));
    pairs.swap(merged);
    batch.clear();
  };
  for (const auto s : sequences) {
    data.decode_attributes(s, ids);
    const std::uint64_t origin = data.item_begin[data.sequence_begin[s]];
    for (auto i = data.sequence_begin[s]; i < data.sequence_begin[s + 1]; ++i)
      for (auto k = data.item_begin[i]; k < data.item_begin[i + 1]; ++k)
        batch.push_back((std::uint64_t{ids[k - origin]} << 32) | data.item_labels[i]);
    if (batch.size() >= kBatch) merge_batch();
  }
  merge_batch();
  index.feature_label.reserve(pairs.size());
  for (const auto key : pairs) {
    ++index.attribute_begin[(key >> 32) + 1];
    index.feature_label.push_back(static_cast<std::uint32_t>(key & 0xffffffffu));
  }
  for (std::size_t a = 0; a < attributes; ++a) index.attribute_begin[a + 1] += index.attribute_begin[a];
  return index;
}

}  // namespace explica::crf
