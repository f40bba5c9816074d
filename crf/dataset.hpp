#pragma once
// Training and evaluation data for the CRF's kernels: every item (token, plan step) is a row of
// one sparse item x attribute matrix X, items of a sequence are consecutive rows, and each item
// has one label id.  State scores are then X * W (W the sparse attribute x label weight matrix)
// and state-feature gradients X^T * P (P the label marginals), which is how
// crf/chain_objective.cpp computes them.
//
// Stored compactly (issue 26: a batch trainer holds the whole corpus, and at 150,000 plan
// sequences the old 4-byte ids, plus a double for every attribute once any value differed from
// 1, took 2.75 GB): each sequence's attribute ids are in an arena of 1 MiB chunks that never
// reallocates, in the narrowest fixed width that holds the sequence's largest id: one byte
// each when all are below 256, two below 65,536, three below 2^24, else four;
// only a sequence with some value other than 1 keeps its values (all of them, so the kernels
// index them like the ids).  Fixed widths because training decodes every sequence at every
// evaluation: a varint's length is known only once its bytes are read, so decoding was one
// dependent load after another, 15 % of the training time on the rover corpus (596 attributes,
// whose varints took 1.7 bytes on average: two bytes each is 18 % more for the ids, 4x faster;
// CoNLL-2000's 336,000 attributes in three bytes each, where varints were 6.6 % of its training
// time).
// Binary attributes cost no value at all.  The kernels decode one sequence at a time into a
// per-thread buffer (sequence_view in crf/chain_inference.hpp); the ids, values and their order
// are exactly the old storage's, so every sum and every model is the same bits.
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

// Elements appended in runs that stay contiguous, in chunks of about 1 MiB that are never moved
// (no reallocation, so no copy of the corpus while it grows); a run longer than a chunk gets a
// chunk of its own.  A position is (chunk << 32) | offset.
template <class T>
class ChunkArena {
 public:
  std::uint64_t append(const T* first, std::size_t count);
  const T* at(std::uint64_t position) const {
    return chunks_[position >> 32].data() + (position & 0xffffffffu);
  }
  std::size_t bytes() const;

 private:
  static constexpr std::size_t kChunk = (std::size_t{1} << 20) / sizeof(T);
  std::vector<std::vector<T>> chunks_;
};

struct Dataset {
  Dictionary attributes;
  Dictionary labels;
  std::vector<std::uint32_t> sequence_begin{0};  // item range of sequence s: [begin[s], begin[s+1])
  // Item i's attributes are the attribute occurrences [item_begin[i], item_begin[i+1]) of the
  // data set, in the order given (which fixes the order of every sum over them).
  std::vector<std::uint64_t> item_begin{0};
  std::vector<std::uint32_t> item_labels;
  std::vector<std::string> sequence_ids;
  std::vector<std::string> group_ids;            // grouped cross-validation key per sequence
  // Per sequence: where its ids start in `codes` (their format in the top two bits), and where
  // its values start in `values`, or kNoValues when every value of the sequence is 1.
  static constexpr std::uint64_t kNoValues = ~std::uint64_t{0};
  static constexpr unsigned kFormatShift = 62;
  static constexpr std::uint64_t kPositionMask = (std::uint64_t{1} << kFormatShift) - 1;
  static constexpr std::uint64_t kFourBytes = 0, kOneByte = 1, kTwoBytes = 2, kThreeBytes = 3;
  // One sequence's ids as codes, appended to `codes`, in the narrowest width that holds the
  // largest; returns the format.  decode_ids reverses it (n ids into out).
  static std::uint64_t encode_ids(std::span<const std::uint32_t> ids, std::vector<std::uint8_t>& codes);
  static void decode_ids(std::uint64_t format, const std::uint8_t* codes, std::uint64_t n, std::uint32_t* out);
  std::vector<std::uint64_t> sequence_codes;
  std::vector<std::uint64_t> sequence_values;
  ChunkArena<std::uint8_t> codes;
  ChunkArena<double> values;

  std::size_t sequence_count() const { return sequence_begin.size() - 1; }
  std::size_t item_count() const { return item_labels.size(); }
  std::uint64_t attribute_occurrences() const { return item_begin.back(); }
  std::uint32_t sequence_length(std::size_t s) const { return sequence_begin[s + 1] - sequence_begin[s]; }
  // Attribute occurrences of sequence s.
  std::uint64_t sequence_occurrences(std::size_t s) const {
    return item_begin[sequence_begin[s + 1]] - item_begin[sequence_begin[s]];
  }
  // No sequence has a value other than 1.
  bool binary() const { return weighted_sequences == 0; }
  std::size_t weighted_sequences = 0;
  // Sequence s's attribute ids, in order, into `ids` (resized to sequence_occurrences(s)).
  void decode_attributes(std::size_t s, std::vector<std::uint32_t>& ids) const;
  // Sequence s's values, one per occurrence (1 included), or nullptr when they are all 1.
  const double* sequence_value_data(std::size_t s) const {
    return sequence_values[s] == kNoValues ? nullptr : values.at(sequence_values[s]);
  }
  // Item i's attributes (ids and values), decoded: for tests and tools, not for kernels.
  std::vector<AttributeValue> item_attributes(std::size_t item) const;
  // Bytes held for the attribute occurrences (codes, values, item offsets), for the benchmarks.
  std::size_t storage_bytes() const;
};

class DatasetBuilder {
 public:
  DatasetBuilder();
  // Goes on building a finished data set (more sequences after it; its ids stay).
  explicit DatasetBuilder(Dataset data);
  // Adds one item of the sequence being built.
  void add_item(std::span<const NamedAttribute> attributes, std::string_view label);
  // Ends the sequence being built (no-op when it has no item).
  void end_sequence(std::string sequence_id = {}, std::string group_id = {});
  std::size_t pending_items() const;
  // Ends the pending sequence and hands the data set over.
  Dataset finish();

 private:
  Dataset data_;
  // The sequence being built, encoded when it ends (only then is it known whether it needs its
  // values).  Reused from sequence to sequence: no allocation per item.
  std::vector<std::uint32_t> pending_ids_;
  std::vector<double> pending_values_;
  bool pending_weighted_ = false;
  std::vector<std::uint8_t> pending_codes_;
};

// The ids of all sequences, 0..n-1 (the usual argument where a subset is accepted).
std::vector<std::uint32_t> all_sequences(const Dataset& data);

}  // namespace explica::crf
