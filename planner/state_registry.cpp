#include "planner/state_registry.hpp"

#include <algorithm>
#include <cstring>

namespace explica::planner {

StateRegistry::StateRegistry(std::size_t num_facts)
    : StateRegistry(std::make_shared<const StatePacker>(StatePacker::per_fact(num_facts))) {}

StateRegistry::StateRegistry(std::shared_ptr<const StatePacker> packer)
    : packer_(std::move(packer)), num_words_(packer_->num_words()), table_(1024, kNoState), scratch_(num_words_, 0) {}

std::size_t StateRegistry::slot_of(const std::uint64_t* words, std::uint64_t hash) const {
  const std::size_t mask = table_.size() - 1;
  std::size_t slot = static_cast<std::size_t>(hash) & mask;
  for (;;) {
    StateId id = table_[slot];
    if (id == kNoState) return slot;
    if (std::memcmp(packed(static_cast<std::size_t>(id)), words, num_words_ * 8) == 0) return slot;
    slot = (slot + 1) & mask;
  }
}

void StateRegistry::grow() {
  std::vector<StateId> bigger(table_.size() * 2, kNoState);
  table_.swap(bigger);
  bigger = {};
  for (std::size_t id = 0; id < count_; ++id) {
    const std::uint64_t* w = packed(id);
    table_[slot_of(w, hash_state_words(w, num_words_))] = static_cast<StateId>(id);
  }
}

StateId StateRegistry::insert(const State& s, bool& inserted) {
  packer_->pack(s, scratch_.data());
  const std::uint64_t* w = scratch_.data();
  std::size_t slot = slot_of(w, hash_state_words(w, num_words_));
  if (table_[slot] != kNoState) {
    inserted = false;
    return table_[slot];
  }
  inserted = true;
  const std::size_t id = count_++;
  if (id / kChunkStates == chunks_.size())
    chunks_.push_back(std::make_unique_for_overwrite<std::uint64_t[]>(kChunkStates * num_words_));
  std::memcpy(chunks_[id / kChunkStates].get() + (id % kChunkStates) * num_words_, w, num_words_ * 8);
  table_[slot] = static_cast<StateId>(id);
  if (count_ * 4 > table_.size() * 3) grow();
  return static_cast<StateId>(id);
}

StateId StateRegistry::find(const State& s) const {
  packer_->pack(s, scratch_.data());
  const std::uint64_t* w = scratch_.data();
  return table_[slot_of(w, hash_state_words(w, num_words_))];
}

void StateRegistry::get(StateId id, State& out) const { packer_->unpack(packed(static_cast<std::size_t>(id)), out); }

State StateRegistry::get(StateId id) const {
  State s;
  get(id, s);
  return s;
}

}  // namespace explica::planner
