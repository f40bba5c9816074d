#pragma once
// Compact states: one bit per fluent fact, packed in 64-bit words.
#include <cstdint>
#include <vector>

namespace explica::planner {

using FactId = std::int32_t;
using OperatorId = std::int32_t;
inline constexpr OperatorId kNoOperator = -1;

class State {
 public:
  State() = default;
  explicit State(std::size_t num_facts) : words_((num_facts + 63) / 64, 0) {}

  bool test(FactId f) const { return (words_[static_cast<std::size_t>(f) >> 6] >> (f & 63)) & 1u; }
  void set(FactId f) { words_[static_cast<std::size_t>(f) >> 6] |= std::uint64_t{1} << (f & 63); }
  void reset(FactId f) { words_[static_cast<std::size_t>(f) >> 6] &= ~(std::uint64_t{1} << (f & 63)); }

  const std::vector<std::uint64_t>& words() const { return words_; }
  std::vector<std::uint64_t>& words() { return words_; }
  std::size_t num_words() const { return words_.size(); }

  // The facts that hold, ascending.
  std::vector<FactId> facts() const;
  std::uint64_t hash() const;

  friend bool operator==(const State& a, const State& b) { return a.words_ == b.words_; }

 private:
  std::vector<std::uint64_t> words_;
};

// Calls on_fact(FactId) for every fact that holds, ascending, without allocating.
template <class OnFact>
void for_each_fact(const State& s, OnFact&& on_fact) {
  const auto& words = s.words();
  for (std::size_t w = 0; w < words.size(); ++w) {
    std::uint64_t bits = words[w];
    while (bits) {
      on_fact(static_cast<FactId>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(bits))));
      bits &= bits - 1;
    }
  }
}

// XXH3 over packed words: the hash every state table uses (stable across runs and machines).
std::uint64_t hash_state_words(const std::uint64_t* words, std::size_t num_words);

struct StateHash {
  std::size_t operator()(const State& s) const { return static_cast<std::size_t>(s.hash()); }
};

}  // namespace explica::planner
