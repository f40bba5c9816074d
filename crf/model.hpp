#pragma once
// A trained CRF: dictionaries, feature index and weights.  Immutable once built; every const
// member is safe to call from any number of threads at once (scratch memory is per thread).
//
//   crf::Model model = crf::load_model("model.rec");           // crf/model_file.hpp
//   crf::EncodedSequence seq;
//   for (auto& item : items) model.encode_item(item_attributes, seq);  // unknown names ignored
//   std::vector<std::uint32_t> y = model.tag(seq);             // Viterbi
//   model.label_name(y[0]);
//
// For extending a decoded prefix item by item (FF-EXPD), see crf/chain_state.hpp.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "crf/chain_inference.hpp"
#include "crf/dataset.hpp"
#include "crf/dictionary.hpp"
#include "crf/feature_index.hpp"

namespace explica::crf {

// Items in the model's attribute ids, ready for inference.
struct EncodedSequence {
  std::vector<std::uint64_t> item_begin{0};
  std::vector<std::uint32_t> attribute_ids;
  std::vector<double> values;
  std::size_t length() const { return item_begin.size() - 1; }
  void add_item(std::span<const AttributeValue> attributes);
  void clear();
  SequenceView view() const { return {item_begin, attribute_ids.data(), values.data()}; }
  // Items [first, first + count) as a sequence of their own.
  EncodedSequence slice(std::size_t first, std::size_t count) const;
};

class Model {
 public:
  Model() = default;
  Model(Dictionary attributes, Dictionary labels, FeatureIndex index, std::vector<double> weights);

  const Dictionary& attributes() const { return attributes_; }
  const Dictionary& labels() const { return labels_; }
  const FeatureIndex& index() const { return index_; }
  const std::vector<double>& weights() const { return weights_; }
  const TransitionTables& tables() const { return tables_; }
  std::uint32_t label_count() const { return index_.label_count; }
  std::string_view label_name(std::uint32_t id) const { return labels_.name(id); }

  // Appends one item, translating names to ids; attributes the model does not know are dropped.
  void encode_item(std::span<const NamedAttribute> attributes, EncodedSequence& into) const;
  // Re-expresses items of a data set (with its own dictionary) in the model's ids.
  EncodedSequence encode(const Dataset& data, std::size_t sequence) const;

  // Viterbi labels; `score` (optional) gets the best path's unnormalised log potential.
  std::vector<std::uint32_t> tag(const EncodedSequence& sequence, double* score = nullptr) const;
  void tag(const EncodedSequence& sequence, std::vector<std::uint32_t>& labels) const;
  // P(y_t = j | x) as a T x L row-major matrix.
  std::vector<double> marginals(const EncodedSequence& sequence) const;
  double log_partition(const EncodedSequence& sequence) const;
  // log p(labels | x).
  double log_probability(const EncodedSequence& sequence, std::span<const std::uint32_t> labels) const;
  // Unnormalised log potential of a label sequence.
  double path_score(const EncodedSequence& sequence, std::span<const std::uint32_t> labels) const;
  // State scores (T x L) for a sequence: the per-item part of every path score.
  void state_scores(const EncodedSequence& sequence, std::vector<double>& scores) const;
  // One item's row of state scores (row.size() == label_count()), the same sums in the same
  // order as state_scores, so a caller may cache rows of recurring items bit for bit.
  void item_scores(std::span<const AttributeValue> item, std::span<double> row) const;

  // Non-zero weights.
  std::size_t active_features() const;

 private:
  Dictionary attributes_;
  Dictionary labels_;
  FeatureIndex index_;
  std::vector<double> weights_;
  TransitionTables tables_;
};

}  // namespace explica::crf
