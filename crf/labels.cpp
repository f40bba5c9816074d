#include "crf/labels.hpp"

#include <algorithm>
#include <stdexcept>

namespace explica::crf {

std::string label_set(std::vector<std::string> tasks) {
  std::sort(tasks.begin(), tasks.end());
  tasks.erase(std::unique(tasks.begin(), tasks.end()), tasks.end());
  std::erase(tasks, std::string(kEmptyLabelSet));
  if (tasks.empty()) return std::string(kEmptyLabelSet);
  std::string joined;
  for (const auto& t : tasks) {
    if (t.find_first_of("+>") != std::string::npos)
      throw std::invalid_argument("task name '" + t + "' contains '+' or '>'");
    if (!joined.empty()) joined += '+';
    joined += t;
  }
  return joined;
}

std::vector<std::string> split_label_set(std::string_view label) {
  std::vector<std::string> tasks;
  if (label.empty() || label == kEmptyLabelSet) return tasks;
  std::size_t start = 0;
  while (true) {
    const auto plus = label.find('+', start);
    tasks.emplace_back(label.substr(start, plus - start));
    if (plus == std::string_view::npos) break;
    start = plus + 1;
  }
  return tasks;
}

std::string pair_label(const std::vector<std::string>& current, const std::vector<std::string>& next) {
  return label_set(current) + ">" + label_set(next);
}

std::pair<std::vector<std::string>, std::vector<std::string>> split_pair_label(std::string_view label) {
  const auto gt = label.find('>');
  if (gt == std::string_view::npos) throw std::invalid_argument("not a pair label: '" + std::string(label) + "'");
  return {split_label_set(label.substr(0, gt)), split_label_set(label.substr(gt + 1))};
}

}  // namespace explica::crf
