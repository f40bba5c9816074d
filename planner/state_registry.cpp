#include "planner/state_registry.hpp"

#include <algorithm>
#include <cstring>

namespace explica::planner {

StateRegistry::StateRegistry(std::size_t num_facts)
    : StateRegistry(std::make_shared<const StatePacker>(StatePacker::per_fact(num_facts))) {}

StateRegistry::StateRegistry(std::shared_ptr<const StatePacker> packer)
    : packer_(std::move(packer)), num_words_(packer_->num_words()), table_(1024, kNoState), tags_(1024, 0), scratch_(num_words_, 0) {}

namespace {
std::uint8_t tag_of(std::uint64_t hash) { return static_cast<std::uint8_t>(hash >> 56); }
}  // namespace

std::size_t StateRegistry::slot_of(const std::uint64_t* words, std::uint64_t hash) const {
  const std::size_t mask = table_.size() - 1;
  const std::uint8_t tag = tag_of(hash);
  std::size_t slot = static_cast<std::size_t>(hash) & mask;
  for (;;) {
    StateId id = table_[slot];
    if (id == kNoState) return slot;
    if (tags_[slot] == tag) {
      const std::uint64_t* stored = packed(static_cast<std::size_t>(id));
      std::size_t w = 0;
      while (w < num_words_ && stored[w] == words[w]) ++w;
      if (w == num_words_) return slot;
    }
    slot = (slot + 1) & mask;
  }
}

void StateRegistry::grow() {
  // Rehashed from the packed states, so the old table is freed first (no old-plus-new peak).
  const std::size_t size = table_.size() * 2;
  table_ = {};
  tags_ = {};
  table_.assign(size, kNoState);
  tags_.assign(size, 0);
  for (std::size_t id = 0; id < count_; ++id) {
    const std::uint64_t* w = packed(id);
    const std::uint64_t hash = hash_state_words(w, num_words_);
    const std::size_t slot = slot_of(w, hash);
    table_[slot] = static_cast<StateId>(id);
    tags_[slot] = tag_of(hash);
  }
}

StateId StateRegistry::insert(const State& s, bool& inserted) {
  packer_->pack(s, scratch_.data());
  const std::uint64_t* w = scratch_.data();
  const std::uint64_t hash = hash_state_words(w, num_words_);
  std::size_t slot = slot_of(w, hash);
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
  tags_[slot] = tag_of(hash);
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
