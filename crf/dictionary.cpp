#include "crf/dictionary.hpp"

#include <xxhash.h>

#include <stdexcept>

namespace explica::crf {

Dictionary::Hash128 Dictionary::hash_of(std::string_view name) {
  const XXH128_hash_t h = XXH3_128bits(name.data(), name.size());
  return Hash128{h.low64, h.high64};
}

std::size_t Dictionary::probe(const Hash128& hash) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = static_cast<std::size_t>(hash.low) & mask;; i = (i + 1) & mask) {
    const Slot& s = slots_[i];
    if (s.id == kEmpty || s.hash == hash) return i;
  }
}

void Dictionary::grow(std::size_t capacity) {
  std::size_t size = 16;
  while (size < 2 * capacity) size *= 2;
  if (size <= slots_.size()) return;
  std::vector<Slot> old = std::move(slots_);
  slots_.assign(size, Slot{});
  const std::size_t mask = size - 1;
  for (const Slot& s : old) {
    if (s.id == kEmpty) continue;
    std::size_t i = static_cast<std::size_t>(s.hash.low) & mask;
    while (slots_[i].id != kEmpty) i = (i + 1) & mask;
    slots_[i] = s;
  }
}

std::uint32_t Dictionary::intern(std::string_view name) {
  if (2 * (names_.size() + 1) > slots_.size()) grow(names_.size() + 1);
  const Hash128 hash = hash_of(name);
  const std::size_t i = probe(hash);
  if (slots_[i].id != kEmpty) return slots_[i].id;
  const auto id = static_cast<std::uint32_t>(names_.size());
  names_.emplace_back(name);
  slots_[i] = Slot{hash, id};
  return id;
}

std::optional<std::uint32_t> Dictionary::find(std::string_view name) const {
  if (slots_.empty()) return std::nullopt;
  const std::size_t i = probe(hash_of(name));
  if (slots_[i].id == kEmpty) return std::nullopt;
  return slots_[i].id;
}

void Dictionary::reserve(std::size_t n) {
  names_.reserve(n);
  grow(n);
}

Dictionary Dictionary::from_names(std::vector<std::string> names) {
  Dictionary d;
  d.grow(names.size());
  for (std::uint32_t id = 0; id < names.size(); ++id) {
    const Hash128 hash = hash_of(names[id]);
    const std::size_t i = d.probe(hash);
    if (d.slots_[i].id != kEmpty) throw std::invalid_argument("duplicate name in a dictionary: " + names[id]);
    d.slots_[i] = Slot{hash, id};
  }
  d.names_ = std::move(names);
  return d;
}

}  // namespace explica::crf
