#pragma once
// How a step's (current, next) labels become one CRF label and back.  The CRF sees opaque
// strings; here a label set is its sorted members joined by '+', the empty set ∅ is "-", and the
// predictability pair is "current>next" (the paper's L × L), e.g. "START>C", "C>S", "->-".
// Explicability-only corpora (the blocks study) use just the current part.
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages {

enum class LabelScheme { Pair, Current };

LabelScheme parse_label_scheme(std::string_view name);  // "pair" | "current"; throws std::invalid_argument

std::string encode_label_set(std::vector<std::string> set);
std::vector<std::string> decode_label_set(std::string_view text);

std::string encode_step_label(const formats::StepLabel& label, LabelScheme scheme);
formats::StepLabel decode_step_label(std::string_view text, LabelScheme scheme);

}  // namespace explica::stages
