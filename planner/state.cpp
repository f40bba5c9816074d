#include "planner/state.hpp"

#include <xxhash.h>

#include <bit>

namespace explica::planner {

std::vector<FactId> State::facts() const {
  std::vector<FactId> out;
  for (std::size_t w = 0; w < words_.size(); ++w) {
    std::uint64_t bits = words_[w];
    while (bits) {
      out.push_back(static_cast<FactId>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits))));
      bits &= bits - 1;
    }
  }
  return out;
}

std::uint64_t hash_state_words(const std::uint64_t* words, std::size_t num_words) {
  return XXH3_64bits(words, num_words * sizeof(std::uint64_t));
}

std::uint64_t State::hash() const { return hash_state_words(words_.data(), words_.size()); }

}  // namespace explica::planner
