#pragma once
// Interns states of one task: each distinct state gets a dense id (0, 1, 2, ... in insertion
// order).  States are packed by a StatePacker (at-most-one groups as finite-domain variables, or
// one bit per fact) into fixed-size chunks of one contiguous buffer each, so that storing a state
// never allocates on its own and growing never copies (no vector doubling, whose old and new
// arrays would both count towards peak memory).  An open-addressing table of ids (linear probing,
// XXH3 of the packed words, at most 3/4 full) finds them; a parallel byte per slot holds 8 more
// bits of the hash, so that a probe reads a stored state only when those bits match.  Ids do not depend on the hash or the
// layout, so packing changes no search's behaviour.
#include <cstdint>
#include <memory>
#include <vector>

#include "planner/state.hpp"
#include "planner/state_packer.hpp"

namespace explica::planner {

using StateId = std::int32_t;
inline constexpr StateId kNoState = -1;

class StateRegistry {
 public:
  // One bit per fact.
  explicit StateRegistry(std::size_t num_facts);
  explicit StateRegistry(std::shared_ptr<const StatePacker> packer);

  // Id of `s`, inserting it when new; `inserted` tells which.
  StateId insert(const State& s, bool& inserted);
  // Id of `s` or kNoState.
  StateId find(const State& s) const;
  // Unpacks state `id` into `out`.
  void get(StateId id, State& out) const;
  State get(StateId id) const;
  std::size_t size() const { return count_; }
  std::size_t words_per_state() const { return num_words_; }
  // Bytes held: packed chunks, the table and the chunk index.
  std::size_t memory_bytes() const {
    return chunks_.size() * kChunkStates * num_words_ * 8 + table_.capacity() * (sizeof(StateId) + 1) +
           chunks_.capacity() * sizeof(chunks_[0]);
  }
  const StatePacker& packer() const { return *packer_; }

 private:
  static constexpr std::size_t kChunkStates = std::size_t{1} << 14;
  const std::uint64_t* packed(std::size_t id) const {
    return chunks_[id / kChunkStates].get() + (id % kChunkStates) * num_words_;
  }
  std::size_t slot_of(const std::uint64_t* words, std::uint64_t hash) const;
  void grow();

  std::shared_ptr<const StatePacker> packer_;
  std::size_t num_words_;
  std::vector<std::unique_ptr<std::uint64_t[]>> chunks_;
  std::vector<StateId> table_;
  std::vector<std::uint8_t> tags_;  // bits 56-63 of the hash of the state in each slot
  std::size_t count_ = 0;
  mutable std::vector<std::uint64_t> scratch_;
};

}  // namespace explica::planner
