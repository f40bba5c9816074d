#include "crf/metrics.hpp"

#include <stdexcept>
#include <string_view>

namespace explica::crf {
namespace {

struct Tag {
  std::string_view prefix;  // "B", "I", "O", "E", "S", ...
  std::string_view type;
};

Tag split_tag(std::string_view label) {
  if (label == "O" || label.empty()) return {"O", ""};
  const auto dash = label.find('-');
  if (dash == std::string_view::npos) return {label, ""};
  return {label.substr(0, dash), label.substr(dash + 1)};
}

// conlleval.pl's endOfChunk and startOfChunk.
bool end_of_chunk(const Tag& prev, const Tag& cur) {
  const auto p = prev.prefix, t = cur.prefix;
  if (p == "B" && (t == "B" || t == "O")) return true;
  if (p == "I" && (t == "B" || t == "O")) return true;
  if (p == "E" && (t == "E" || t == "I" || t == "O")) return true;
  if (p != "O" && p != "." && prev.type != cur.type) return true;
  if (p == "]" || p == "[") return true;
  return false;
}

bool start_of_chunk(const Tag& prev, const Tag& cur) {
  const auto p = prev.prefix, t = cur.prefix;
  if ((p == "B" || p == "I" || p == "O") && t == "B") return true;
  if (p == "O" && (t == "I" || t == "E")) return true;
  if (p == "E" && (t == "E" || t == "I")) return true;
  if (t != "O" && t != "." && prev.type != cur.type) return true;
  if (t == "[" || t == "]") return true;
  return false;
}

}  // namespace

ChunkScore conll_chunks(const std::vector<std::string>& gold, const std::vector<std::string>& predicted) {
  if (gold.size() != predicted.size()) throw std::invalid_argument("conll_chunks: sequences differ in length");
  ChunkScore score;
  Tag last_gold{"O", ""}, last_guess{"O", ""};
  bool in_correct = false;
  auto step = [&](const Tag& g, const Tag& p) {
    if (in_correct) {
      const bool end_g = end_of_chunk(last_gold, g), end_p = end_of_chunk(last_guess, p);
      if (end_g && end_p && last_guess.type == last_gold.type) {
        in_correct = false;
        ++score.correct;
      } else if (end_g != end_p || p.type != g.type) {
        in_correct = false;
      }
    }
    const bool start_g = start_of_chunk(last_gold, g), start_p = start_of_chunk(last_guess, p);
    if (start_g && start_p && p.type == g.type) in_correct = true;
    if (start_g) ++score.gold;
    if (start_p) ++score.predicted;
    last_gold = g;
    last_guess = p;
  };
  for (std::size_t i = 0; i < gold.size(); ++i) step(split_tag(gold[i]), split_tag(predicted[i]));
  step(Tag{"O", ""}, Tag{"O", ""});  // the sentence boundary closes open chunks
  if (in_correct) ++score.correct;
  return score;
}

void TaggingEvaluator::add(const std::vector<std::string>& gold, const std::vector<std::string>& predicted) {
  if (gold.size() != predicted.size()) throw std::invalid_argument("TaggingEvaluator: sequences differ in length");
  bool all = true;
  for (std::size_t i = 0; i < gold.size(); ++i) {
    const bool ok = gold[i] == predicted[i];
    all = all && ok;
    correct_ += ok;
    ++labels_[gold[i]].gold;
    ++labels_[predicted[i]].predicted;
    if (ok) ++labels_[gold[i]].correct;
  }
  items_ += gold.size();
  ++sequences_;
  correct_sequences_ += all;
  const ChunkScore c = conll_chunks(gold, predicted);
  chunks_.gold += c.gold;
  chunks_.predicted += c.predicted;
  chunks_.correct += c.correct;
}

double TaggingEvaluator::macro_f1() const {
  if (labels_.empty()) return 0.0;
  double sum = 0;
  for (const auto& [name, s] : labels_) sum += s.f1();
  return sum / double(labels_.size());
}

}  // namespace explica::crf
