#pragma once
// Labels are opaque strings to the CRF.  The paper's label space L = 2^T (a set of tasks) and
// the (current, next) pair used for predictability are encoded as canonical strings, so that
// equal sets are equal strings and a model never depends on the order a labeler listed tasks:
//   set    {S, C}        -> "C+S"   (sorted, '+'-joined, duplicates removed; ∅ -> "-")
//   pair   ({C}, {S})    -> "C>S"
// Task names must not contain '+', '>' or be "-".
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace explica::crf {

inline constexpr std::string_view kEmptyLabelSet = "-";

std::string label_set(std::vector<std::string> tasks);
std::vector<std::string> split_label_set(std::string_view label);
std::string pair_label(const std::vector<std::string>& current, const std::vector<std::string>& next);
// Inverse of pair_label; throws std::invalid_argument when `label` has no '>'.
std::pair<std::vector<std::string>, std::vector<std::string>> split_pair_label(std::string_view label);

}  // namespace explica::crf
