#pragma once
// Training and evaluation data in the form the CRF's kernels read: every item (token, plan
// step) is a row of one sparse item x attribute matrix X in CSR form, items of a sequence are
// consecutive rows, and each item has one label id.  State scores are then X * W (W the sparse
// attribute x label weight matrix) and state-feature gradients X^T * P (P the label marginals),
// which is how crf/chain_objective.cpp computes them.
//
// Build one with DatasetBuilder from (attributes, label) items, or with the readers in
// crf/crfsuite_text.hpp and crf/feature_sequence_data.hpp.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "crf/dictionary.hpp"

namespace explica::crf {

// One attribute of one item: its dictionary id and its value (1 for a binary attribute).
struct AttributeValue {
  std::uint32_t id = 0;
  double value = 1.0;
};

// An attribute given by name, as readers and callers produce it before ids exist.
struct NamedAttribute {
  std::string_view name;
  double value = 1.0;
};

struct Dataset {
  Dictionary attributes;
  Dictionary labels;
  std::vector<std::uint32_t> sequence_begin{0};  // item range of sequence s: [begin[s], begin[s+1])
  std::vector<std::uint64_t> item_begin{0};      // row range of item i in attribute_ids/values
  std::vector<std::uint32_t> attribute_ids;
  std::vector<double> values;                    // empty while every value is 1 (binary data)
  std::vector<std::uint32_t> item_labels;
  std::vector<std::string> sequence_ids;
  std::vector<std::string> group_ids;            // grouped cross-validation key per sequence

  std::size_t sequence_count() const { return sequence_begin.size() - 1; }
  std::size_t item_count() const { return item_labels.size(); }
  std::uint32_t sequence_length(std::size_t s) const { return sequence_begin[s + 1] - sequence_begin[s]; }
  bool binary() const { return values.empty(); }
  double value_at(std::uint64_t k) const { return values.empty() ? 1.0 : values[k]; }
};

class DatasetBuilder {
 public:
  DatasetBuilder();
  // Adds one item of the sequence being built.
  void add_item(std::span<const NamedAttribute> attributes, std::string_view label);
  // Ends the sequence being built (no-op when it has no item).
  void end_sequence(std::string sequence_id = {}, std::string group_id = {});
  std::size_t pending_items() const;
  // Ends the pending sequence and hands the data set over.
  Dataset finish();

 private:
  Dataset data_;
};

// The ids of all sequences, 0..n-1 (the usual argument where a subset is accepted).
std::vector<std::uint32_t> all_sequences(const Dataset& data);

}  // namespace explica::crf
