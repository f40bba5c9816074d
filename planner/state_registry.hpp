#pragma once
// Interns states of one task: each distinct state gets a dense id; packed words live in one
// contiguous array and an open-addressing table (XXH3 hashes) finds them.
#include <cstdint>
#include <vector>

#include "planner/state.hpp"

namespace explica::planner {

using StateId = std::int32_t;
inline constexpr StateId kNoState = -1;

class StateRegistry {
 public:
  explicit StateRegistry(std::size_t num_facts);

  // Id of `s`, inserting it when new; `inserted` tells which.
  StateId insert(const State& s, bool& inserted);
  // Id of `s` or kNoState.
  StateId find(const State& s) const;
  void get(StateId id, State& out) const;
  State get(StateId id) const;
  std::size_t size() const { return count_; }
  std::size_t memory_bytes() const { return words_.capacity() * 8 + table_.capacity() * sizeof(StateId); }

 private:
  std::size_t slot_of(const std::uint64_t* words, std::uint64_t hash) const;
  void grow();

  std::size_t num_words_;
  std::vector<std::uint64_t> words_;
  std::vector<StateId> table_;
  std::size_t count_ = 0;
};

}  // namespace explica::planner
