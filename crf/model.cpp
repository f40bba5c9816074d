#include "crf/model.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace explica::crf {

void EncodedSequence::add_item(std::span<const AttributeValue> attributes) {
  for (const auto& a : attributes) {
    attribute_ids.push_back(a.id);
    values.push_back(a.value);
  }
  item_begin.push_back(attribute_ids.size());
}

void EncodedSequence::clear() {
  item_begin.assign(1, 0);
  attribute_ids.clear();
  values.clear();
}

EncodedSequence EncodedSequence::slice(std::size_t first, std::size_t count) const {
  EncodedSequence out;
  const auto from = item_begin[first], to = item_begin[first + count];
  out.attribute_ids.assign(attribute_ids.begin() + static_cast<std::ptrdiff_t>(from),
                           attribute_ids.begin() + static_cast<std::ptrdiff_t>(to));
  out.values.assign(values.begin() + static_cast<std::ptrdiff_t>(from), values.begin() + static_cast<std::ptrdiff_t>(to));
  for (std::size_t t = 1; t <= count; ++t) out.item_begin.push_back(item_begin[first + t] - from);
  return out;
}

Model::Model(Dictionary attributes, Dictionary labels, FeatureIndex index, std::vector<double> weights)
    : attributes_(std::move(attributes)), labels_(std::move(labels)), index_(std::move(index)), weights_(std::move(weights)) {
  if (weights_.size() != index_.feature_count()) throw std::invalid_argument("CRF model: weight count does not match features");
  if (labels_.size() != index_.label_count) throw std::invalid_argument("CRF model: label count does not match features");
  tables_ = make_transition_tables(index_, weights_);
}

void Model::encode_item(std::span<const NamedAttribute> attributes, EncodedSequence& into) const {
  // In chunks on the stack, so that Dictionary::find_all overlaps the table reads of a chunk.
  constexpr std::size_t kChunk = 32;
  std::array<std::string_view, kChunk> names;
  std::array<std::uint32_t, kChunk> ids;
  for (std::size_t first = 0; first < attributes.size(); first += kChunk) {
    const std::size_t n = std::min(kChunk, attributes.size() - first);
    for (std::size_t k = 0; k < n; ++k) names[k] = attributes[first + k].name;
    attributes_.find_all(std::span(names.data(), n), std::span(ids.data(), n));
    for (std::size_t k = 0; k < n; ++k) {
      if (ids[k] == Dictionary::kUnknown) continue;
      into.attribute_ids.push_back(ids[k]);
      into.values.push_back(attributes[first + k].value);
    }
  }
  into.item_begin.push_back(into.attribute_ids.size());
}

EncodedSequence Model::encode(const Dataset& data, std::size_t sequence) const {
  EncodedSequence out;
  const bool same_dictionary = &data.attributes == &attributes_;
  std::vector<std::uint32_t> ids;
  data.decode_attributes(sequence, ids);
  const double* values = data.sequence_value_data(sequence);
  const std::uint64_t origin = data.item_begin[data.sequence_begin[sequence]];
  for (auto i = data.sequence_begin[sequence]; i < data.sequence_begin[sequence + 1]; ++i) {
    for (auto k = data.item_begin[i] - origin; k < data.item_begin[i + 1] - origin; ++k) {
      const std::uint32_t a = ids[k];
      std::uint32_t id = a;
      if (!same_dictionary) {
        auto found = attributes_.find(data.attributes.name(a));
        if (!found) continue;
        id = *found;
      }
      out.attribute_ids.push_back(id);
      out.values.push_back(values ? values[k] : 1.0);
    }
    out.item_begin.push_back(out.attribute_ids.size());
  }
  return out;
}

namespace {
Workspace& thread_workspace() {
  thread_local Workspace ws;
  return ws;
}
}  // namespace

void Model::state_scores(const EncodedSequence& sequence, std::vector<double>& scores) const {
  scores.resize(sequence.length() * label_count());
  compute_state_scores(index_, weights_, sequence.view(), scores);
}

void Model::item_scores(std::span<const AttributeValue> item, std::span<double> row) const {
  if (row.size() != label_count()) throw std::invalid_argument("item_scores: one score per label expected");
  std::fill(row.begin(), row.end(), 0.0);
  const std::uint32_t* begin = index_.attribute_begin.data();
  const std::uint32_t* label = index_.feature_label.data();
  const double* w = weights_.data();
  const std::size_t attributes = index_.attribute_count();
  for (const AttributeValue& a : item) {
    if (a.id >= attributes) continue;
    for (std::uint32_t p = begin[a.id]; p < begin[a.id + 1]; ++p) row[label[p]] += w[p] * a.value;
  }
}

void Model::tag(const EncodedSequence& sequence, std::vector<std::uint32_t>& labels) const {
  const std::size_t T = sequence.length();
  labels.resize(T);
  if (T == 0) return;
  Workspace& ws = thread_workspace();
  ws.reserve(T, label_count());
  compute_state_scores(index_, weights_, sequence.view(), ws.scores);
  viterbi(tables_, T, ws, labels);
}

std::vector<std::uint32_t> Model::tag(const EncodedSequence& sequence, double* score) const {
  const std::size_t T = sequence.length();
  std::vector<std::uint32_t> labels(T);
  if (T == 0) {
    if (score) *score = 0;
    return labels;
  }
  Workspace& ws = thread_workspace();
  ws.reserve(T, label_count());
  compute_state_scores(index_, weights_, sequence.view(), ws.scores);
  const double best = viterbi(tables_, T, ws, labels);
  if (score) *score = best;
  return labels;
}

std::vector<double> Model::marginals(const EncodedSequence& sequence) const {
  const std::size_t T = sequence.length();
  const std::uint32_t L = label_count();
  Workspace& ws = thread_workspace();
  ws.reserve(T, L);
  compute_state_scores(index_, weights_, sequence.view(), ws.scores);
  forward_backward(tables_, T, ws);
  return std::vector<double>(ws.marginals.begin(), ws.marginals.begin() + static_cast<std::ptrdiff_t>(T * L));
}

double Model::log_partition(const EncodedSequence& sequence) const {
  const std::size_t T = sequence.length();
  Workspace& ws = thread_workspace();
  ws.reserve(T, label_count());
  compute_state_scores(index_, weights_, sequence.view(), ws.scores);
  return crf::log_partition(tables_, T, ws);
}

double Model::path_score(const EncodedSequence& sequence, std::span<const std::uint32_t> labels) const {
  const std::size_t T = sequence.length();
  if (labels.size() != T) throw std::invalid_argument("path_score: one label per item expected");
  if (T == 0) return 0;
  const std::uint32_t L = label_count();
  std::vector<double> scores;
  state_scores(sequence, scores);
  double s = tables_.log_start[labels[0]] + tables_.log_end[labels[T - 1]];
  for (std::size_t t = 0; t < T; ++t) {
    s += scores[t * L + labels[t]];
    if (t > 0) s += tables_.log_transition[std::size_t{labels[t - 1]} * L + labels[t]];
  }
  return s;
}

double Model::log_probability(const EncodedSequence& sequence, std::span<const std::uint32_t> labels) const {
  return path_score(sequence, labels) - log_partition(sequence);
}

std::size_t Model::active_features() const {
  return static_cast<std::size_t>(std::count_if(weights_.begin(), weights_.end(), [](double w) { return w != 0; }));
}

}  // namespace explica::crf
