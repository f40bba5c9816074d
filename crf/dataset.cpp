#include "crf/dataset.hpp"

#include <numeric>

namespace explica::crf {

DatasetBuilder::DatasetBuilder() = default;

void DatasetBuilder::add_item(std::span<const NamedAttribute> attributes, std::string_view label) {
  for (const auto& a : attributes) {
    const std::uint32_t id = data_.attributes.intern(a.name);
    // Values are stored only once one differs from 1; then every attribute so far gets its 1.
    // (Tested on the flag, not on values' emptiness: the data set's very first attribute may be
    // the one whose value differs, and its value was lost when values was still empty.)
    bool weighted = !data_.values.empty();
    if (a.value != 1.0 && !weighted) {
      data_.values.assign(data_.attribute_ids.size(), 1.0);
      weighted = true;
    }
    data_.attribute_ids.push_back(id);
    if (weighted) data_.values.push_back(a.value);
  }
  data_.item_begin.push_back(data_.attribute_ids.size());
  data_.item_labels.push_back(data_.labels.intern(label));
}

std::size_t DatasetBuilder::pending_items() const { return data_.item_labels.size() - data_.sequence_begin.back(); }

void DatasetBuilder::end_sequence(std::string sequence_id, std::string group_id) {
  if (pending_items() == 0) return;
  data_.sequence_begin.push_back(static_cast<std::uint32_t>(data_.item_labels.size()));
  if (sequence_id.empty()) sequence_id = std::to_string(data_.sequence_ids.size());
  if (group_id.empty()) group_id = sequence_id;
  data_.sequence_ids.push_back(std::move(sequence_id));
  data_.group_ids.push_back(std::move(group_id));
}

Dataset DatasetBuilder::finish() {
  end_sequence();
  Dataset out = std::move(data_);
  data_ = Dataset{};
  return out;
}

std::vector<std::uint32_t> all_sequences(const Dataset& data) {
  std::vector<std::uint32_t> ids(data.sequence_count());
  std::iota(ids.begin(), ids.end(), 0u);
  return ids;
}

}  // namespace explica::crf
