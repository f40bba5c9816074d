#include "crf/dataset.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace explica::crf {

template <class T>
std::uint64_t ChunkArena<T>::append(const T* first, std::size_t count) {
  if (count > 0xffffffffu) throw std::length_error("a sequence of more than 2^32 attribute occurrences");
  if (chunks_.empty() || chunks_.back().capacity() - chunks_.back().size() < count) {
    chunks_.emplace_back();
    chunks_.back().reserve(std::max(kChunk, count));
  }
  auto& chunk = chunks_.back();
  // (The top two bits stay free for Dataset's code formats: 2^30 chunks would be a petabyte.)
  const std::uint64_t position = (std::uint64_t{chunks_.size() - 1} << 32) | chunk.size();
  chunk.insert(chunk.end(), first, first + count);
  return position;
}

template <class T>
std::size_t ChunkArena<T>::bytes() const {
  std::size_t total = 0;
  for (const auto& c : chunks_) total += c.capacity() * sizeof(T);
  return total;
}

template class ChunkArena<std::uint8_t>;
template class ChunkArena<double>;

std::uint64_t Dataset::encode_ids(std::span<const std::uint32_t> ids, std::vector<std::uint8_t>& codes) {
  const std::uint32_t largest = ids.empty() ? 0 : *std::max_element(ids.begin(), ids.end());
  const unsigned width = largest < (1u << 8) ? 1 : largest < (1u << 16) ? 2 : largest < (1u << 24) ? 3 : 4;
  for (const std::uint32_t id : ids)
    for (unsigned b = 0; b < width; ++b) codes.push_back(static_cast<std::uint8_t>(id >> (8 * b)));
  return width == 4 ? kFourBytes : width;
}

void Dataset::decode_ids(std::uint64_t format, const std::uint8_t* p, std::uint64_t n, std::uint32_t* out) {
  // One loop per width, each a fixed stride the compiler unrolls (no length to find first).
  switch (format) {
    case kOneByte:
      for (std::uint64_t k = 0; k < n; ++k) out[k] = p[k];
      return;
    case kTwoBytes:
      for (std::uint64_t k = 0; k < n; ++k) out[k] = std::uint32_t{p[2 * k]} | std::uint32_t{p[2 * k + 1]} << 8;
      return;
    case kThreeBytes:
      for (std::uint64_t k = 0; k < n; ++k)
        out[k] = std::uint32_t{p[3 * k]} | std::uint32_t{p[3 * k + 1]} << 8 | std::uint32_t{p[3 * k + 2]} << 16;
      return;
    default:
      for (std::uint64_t k = 0; k < n; ++k)
        out[k] = std::uint32_t{p[4 * k]} | std::uint32_t{p[4 * k + 1]} << 8 | std::uint32_t{p[4 * k + 2]} << 16 |
                 std::uint32_t{p[4 * k + 3]} << 24;
      return;
  }
}

void Dataset::decode_attributes(std::size_t s, std::vector<std::uint32_t>& ids) const {
  const std::uint64_t n = sequence_occurrences(s);
  ids.resize(n);
  const std::uint64_t position = sequence_codes[s];
  decode_ids(position >> kFormatShift, codes.at(position & kPositionMask), n, ids.data());
}

std::vector<AttributeValue> Dataset::item_attributes(std::size_t item) const {
  const auto after = std::upper_bound(sequence_begin.begin(), sequence_begin.end(), static_cast<std::uint32_t>(item));
  const auto s = static_cast<std::size_t>(after - sequence_begin.begin()) - 1;
  std::vector<std::uint32_t> ids;
  decode_attributes(s, ids);
  const double* v = sequence_value_data(s);
  const std::uint64_t origin = item_begin[sequence_begin[s]];
  std::vector<AttributeValue> out;
  for (auto k = item_begin[item]; k < item_begin[item + 1]; ++k)
    out.push_back({ids[k - origin], v ? v[k - origin] : 1.0});
  return out;
}

std::size_t Dataset::storage_bytes() const {
  return codes.bytes() + values.bytes() +
         (item_begin.capacity() + sequence_codes.capacity() + sequence_values.capacity()) * sizeof(std::uint64_t);
}

DatasetBuilder::DatasetBuilder() = default;
DatasetBuilder::DatasetBuilder(Dataset data) : data_(std::move(data)) {}

void DatasetBuilder::add_item(std::span<const NamedAttribute> attributes, std::string_view label) {
  for (const auto& a : attributes) {
    pending_ids_.push_back(data_.attributes.intern(a.name));
    pending_values_.push_back(a.value);
    pending_weighted_ = pending_weighted_ || a.value != 1.0;
  }
  data_.item_begin.push_back(data_.item_begin.back() + attributes.size());
  data_.item_labels.push_back(data_.labels.intern(label));
}

std::size_t DatasetBuilder::pending_items() const { return data_.item_labels.size() - data_.sequence_begin.back(); }

void DatasetBuilder::end_sequence(std::string sequence_id, std::string group_id) {
  if (pending_items() == 0) return;
  pending_codes_.clear();
  const std::uint64_t format = Dataset::encode_ids(pending_ids_, pending_codes_);
  data_.sequence_codes.push_back(data_.codes.append(pending_codes_.data(), pending_codes_.size()) |
                                 format << Dataset::kFormatShift);
  if (pending_weighted_) {
    data_.sequence_values.push_back(data_.values.append(pending_values_.data(), pending_values_.size()));
    ++data_.weighted_sequences;
  } else {
    data_.sequence_values.push_back(Dataset::kNoValues);
  }
  pending_ids_.clear();
  pending_values_.clear();
  pending_weighted_ = false;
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
