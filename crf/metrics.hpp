#pragma once
// Tagging quality: token accuracy, per-label precision/recall/F1 (item level, as `crfsuite tag
// -qt` reports), and chunk precision/recall/F1 by conlleval's definition for IOB labels (a
// chunk counts when its type and both boundaries match).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace explica::crf {

// Counts and precision/recall/F1 of one label (item level) or of conlleval's chunks: one type,
// since both are the same three counts read the same way.
struct PrecisionRecall {
  std::size_t gold = 0, predicted = 0, correct = 0;
  double precision() const { return predicted ? double(correct) / double(predicted) : 0.0; }
  double recall() const { return gold ? double(correct) / double(gold) : 0.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};
using LabelScore = PrecisionRecall;
using ChunkScore = PrecisionRecall;

class TaggingEvaluator {
 public:
  // One sequence's gold and predicted label strings (same length).
  void add(const std::vector<std::string>& gold, const std::vector<std::string>& predicted);
  std::size_t items() const { return items_; }
  std::size_t correct_items() const { return correct_; }
  double accuracy() const { return items_ ? double(correct_) / double(items_) : 0.0; }
  std::size_t sequences() const { return sequences_; }
  std::size_t correct_sequences() const { return correct_sequences_; }
  // Per label, by label name (sorted).
  const std::map<std::string, LabelScore>& labels() const { return labels_; }
  double macro_f1() const;
  // conlleval chunk scores over everything added (meaningful for IOB labels only).
  const ChunkScore& chunks() const { return chunks_; }

 private:
  std::size_t items_ = 0, correct_ = 0, sequences_ = 0, correct_sequences_ = 0;
  std::map<std::string, LabelScore> labels_;
  ChunkScore chunks_;
};

// conlleval's chunk counts for one sentence.
ChunkScore conll_chunks(const std::vector<std::string>& gold, const std::vector<std::string>& predicted);

}  // namespace explica::crf
