#include "stages/label_encoding.hpp"

#include <algorithm>
#include <stdexcept>

namespace explica::stages {

LabelScheme parse_label_scheme(std::string_view name) {
  if (name == "pair") return LabelScheme::Pair;
  if (name == "current") return LabelScheme::Current;
  throw std::invalid_argument("label scheme must be 'pair' or 'current', not '" + std::string(name) + "'");
}

std::string encode_label_set(std::vector<std::string> set) {
  if (set.empty()) return "-";
  std::sort(set.begin(), set.end());
  set.erase(std::unique(set.begin(), set.end()), set.end());
  std::string text;
  for (const auto& task : set) {
    if (task.empty() || task.find_first_of("+>") != std::string::npos || task == "-")
      throw std::invalid_argument("task label '" + task + "' is empty or contains '+', '>' or is '-'");
    if (!text.empty()) text += '+';
    text += task;
  }
  return text;
}

std::vector<std::string> decode_label_set(std::string_view text) {
  std::vector<std::string> set;
  if (text == "-" || text.empty()) return set;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto plus = text.find('+', start);
    set.emplace_back(text.substr(start, plus == std::string_view::npos ? std::string_view::npos : plus - start));
    if (plus == std::string_view::npos) break;
    start = plus + 1;
  }
  return set;
}

std::string encode_step_label(const formats::StepLabel& label, LabelScheme scheme) {
  if (scheme == LabelScheme::Current) return encode_label_set(label.current);
  return encode_label_set(label.current) + ">" + encode_label_set(label.next);
}

formats::StepLabel decode_step_label(std::string_view text, LabelScheme scheme) {
  formats::StepLabel label;
  if (scheme == LabelScheme::Current) {
    label.current = decode_label_set(text);
    return label;
  }
  const auto arrow = text.find('>');
  if (arrow == std::string_view::npos) throw std::invalid_argument("pair label without '>': '" + std::string(text) + "'");
  label.current = decode_label_set(text.substr(0, arrow));
  label.next = decode_label_set(text.substr(arrow + 1));
  return label;
}

}  // namespace explica::stages
