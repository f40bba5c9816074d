#include "crf/dictionary.hpp"

#include <stdexcept>

#include "formats/content_hash.hpp"

namespace explica::crf {

std::size_t Dictionary::probe(std::string_view name, std::uint64_t hash) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = static_cast<std::size_t>(hash) & mask;; i = (i + 1) & mask) {
    const Slot& s = slots_[i];
    if (s.id == kEmpty || (s.hash == hash && names_[s.id] == name)) return i;
  }
}

void Dictionary::grow(std::size_t capacity) {
  std::size_t size = 16;
  while (size < 2 * capacity) size *= 2;
  if (size <= slots_.size()) return;
  slots_.assign(size, Slot{});
  const std::size_t mask = size - 1;
  for (std::uint32_t id = 0; id < names_.size(); ++id) {
    const std::uint64_t hash = formats::hash64(names_[id]);
    std::size_t i = static_cast<std::size_t>(hash) & mask;
    while (slots_[i].id != kEmpty) i = (i + 1) & mask;
    slots_[i] = Slot{hash, id};
  }
}

std::uint32_t Dictionary::intern(std::string_view name) {
  if (2 * (names_.size() + 1) > slots_.size()) grow(2 * (names_.size() + 1));
  const std::uint64_t hash = formats::hash64(name);
  const std::size_t i = probe(name, hash);
  if (slots_[i].id != kEmpty) return slots_[i].id;
  const auto id = static_cast<std::uint32_t>(names_.size());
  names_.emplace_back(name);
  slots_[i] = Slot{hash, id};
  return id;
}

std::optional<std::uint32_t> Dictionary::find(std::string_view name) const {
  if (slots_.empty()) return std::nullopt;
  const std::size_t i = probe(name, formats::hash64(name));
  if (slots_[i].id == kEmpty) return std::nullopt;
  return slots_[i].id;
}

void Dictionary::reserve(std::size_t n) {
  names_.reserve(n);
  grow(n);
}

Dictionary Dictionary::from_names(std::vector<std::string> names) {
  Dictionary d;
  d.names_ = std::move(names);
  d.grow(d.names_.size());
  // grow() placed every name; a duplicate shows as an earlier id found for a later name.
  for (std::uint32_t id = 0; id < d.names_.size(); ++id)
    if (const std::size_t i = d.probe(d.names_[id], formats::hash64(d.names_[id])); d.slots_[i].id != id)
      throw std::invalid_argument("duplicate name in a dictionary: " + d.names_[id]);
  return d;
}

}  // namespace explica::crf
