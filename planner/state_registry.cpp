#include "planner/state_registry.hpp"

#include <algorithm>
#include <cstring>

namespace explica::planner {

StateRegistry::StateRegistry(std::size_t num_facts)
    : num_words_(std::max<std::size_t>(1, (num_facts + 63) / 64)), table_(1024, kNoState) {}

std::size_t StateRegistry::slot_of(const std::uint64_t* words, std::uint64_t hash) const {
  const std::size_t mask = table_.size() - 1;
  std::size_t slot = static_cast<std::size_t>(hash) & mask;
  for (;;) {
    StateId id = table_[slot];
    if (id == kNoState) return slot;
    if (std::memcmp(&words_[static_cast<std::size_t>(id) * num_words_], words, num_words_ * 8) == 0) return slot;
    slot = (slot + 1) & mask;
  }
}

void StateRegistry::grow() {
  std::vector<StateId> bigger(table_.size() * 2, kNoState);
  table_.swap(bigger);
  for (std::size_t id = 0; id < count_; ++id) {
    const std::uint64_t* w = &words_[id * num_words_];
    table_[slot_of(w, hash_state_words(w, num_words_))] = static_cast<StateId>(id);
  }
}

StateId StateRegistry::insert(const State& s, bool& inserted) {
  // States of a task without facts still need one word so that ids stay meaningful.
  std::uint64_t zero = 0;
  const std::uint64_t* w = s.num_words() ? s.words().data() : &zero;
  std::size_t slot = slot_of(w, hash_state_words(w, num_words_));
  if (table_[slot] != kNoState) {
    inserted = false;
    return table_[slot];
  }
  inserted = true;
  StateId id = static_cast<StateId>(count_++);
  words_.insert(words_.end(), w, w + num_words_);
  table_[slot] = id;
  if (count_ * 2 > table_.size()) grow();
  return id;
}

StateId StateRegistry::find(const State& s) const {
  std::uint64_t zero = 0;
  const std::uint64_t* w = s.num_words() ? s.words().data() : &zero;
  return table_[slot_of(w, hash_state_words(w, num_words_))];
}

void StateRegistry::get(StateId id, State& out) const {
  auto& words = out.words();
  words.assign(words_.begin() + static_cast<long>(static_cast<std::size_t>(id) * num_words_),
               words_.begin() + static_cast<long>((static_cast<std::size_t>(id) + 1) * num_words_));
}

State StateRegistry::get(StateId id) const {
  State s;
  get(id, s);
  return s;
}

}  // namespace explica::planner
