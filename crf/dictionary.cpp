#include "crf/dictionary.hpp"

#include <xxhash.h>

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>

namespace explica::crf {

std::uint64_t Dictionary::hash_of(std::string_view name) { return XXH3_64bits(name.data(), name.size()); }

std::size_t Dictionary::probe(std::string_view name, std::uint64_t hash) const {
  const std::size_t mask = slots_.size() - 1;
  const std::uint32_t tag = tag_of(hash);
  for (std::size_t i = static_cast<std::size_t>(hash) & mask;; i = (i + 1) & mask) {
    const Slot& s = slots_[i];
    if (s.id == kUnknown || (s.tag == tag && this->name(s.id) == name)) return i;
  }
}

void Dictionary::grow(std::size_t capacity) {
  std::size_t size = 16;
  while (3 * size < 4 * capacity) size *= 2;
  if (size <= slots_.size()) return;
  std::vector<Slot> old = std::move(slots_);
  slots_.assign(size, Slot{});
  const std::size_t mask = size - 1;
  for (const Slot& s : old) {
    if (s.id == kUnknown) continue;
    // The full hash is not kept, so re-hash the name (growth is rare: capacity doubles).
    std::size_t i = static_cast<std::size_t>(hash_of(name(s.id))) & mask;
    while (slots_[i].id != kUnknown) i = (i + 1) & mask;
    slots_[i] = s;
  }
}

std::uint32_t Dictionary::intern(std::string_view name) {
  if (4 * (size() + 1) > 3 * slots_.size()) grow(size() + 1);
  const std::uint64_t hash = hash_of(name);
  const std::size_t i = probe(name, hash);
  if (slots_[i].id != kUnknown) return slots_[i].id;
  if (bytes_.size() + name.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("dictionary names exceed 4 GiB");
  const auto id = static_cast<std::uint32_t>(size());
  bytes_.append(name);
  ends_.push_back(static_cast<std::uint32_t>(bytes_.size()));
  slots_[i] = Slot{id, tag_of(hash)};
  return id;
}

std::optional<std::uint32_t> Dictionary::find(std::string_view name) const {
  if (slots_.empty()) return std::nullopt;
  const std::size_t i = probe(name, hash_of(name));
  if (slots_[i].id == kUnknown) return std::nullopt;
  return slots_[i].id;
}

void Dictionary::find_all(std::span<const std::string_view> names, std::span<std::uint32_t> ids) const {
  if (names.size() != ids.size()) throw std::invalid_argument("Dictionary::find_all: names and ids differ in size");
  if (slots_.empty()) {
    std::fill(ids.begin(), ids.end(), kUnknown);
    return;
  }
  // In batches: hash and prefetch a batch's first slots, then probe them while they arrive.
  constexpr std::size_t kBatch = 32;
  std::array<std::uint64_t, kBatch> hashes;
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t first = 0; first < names.size(); first += kBatch) {
    const std::size_t n = std::min(kBatch, names.size() - first);
    for (std::size_t k = 0; k < n; ++k) {
      hashes[k] = hash_of(names[first + k]);
      __builtin_prefetch(&slots_[static_cast<std::size_t>(hashes[k]) & mask]);
    }
    for (std::size_t k = 0; k < n; ++k) ids[first + k] = slots_[probe(names[first + k], hashes[k])].id;
  }
}

std::vector<std::string> Dictionary::names() const {
  std::vector<std::string> out;
  out.reserve(size());
  for (std::uint32_t id = 0; id < size(); ++id) out.emplace_back(name(id));
  return out;
}

void Dictionary::reserve(std::size_t names, std::size_t bytes) {
  ends_.reserve(names);
  bytes_.reserve(bytes);
  grow(names);
}

void Dictionary::index_all() {
  slots_.clear();
  grow(size());
  for (std::uint32_t id = 0; id < size(); ++id) {
    const std::string_view n = name(id);
    const std::uint64_t hash = hash_of(n);
    const std::size_t i = probe(n, hash);
    if (slots_[i].id != kUnknown) throw std::invalid_argument("duplicate name in a dictionary: " + std::string(n));
    slots_[i] = Slot{id, tag_of(hash)};
  }
}

Dictionary Dictionary::from_names(const std::vector<std::string>& names) {
  Dictionary d;
  std::size_t bytes = 0;
  for (const auto& n : names) bytes += n.size();
  d.reserve(names.size(), bytes);
  for (const auto& n : names) {
    if (d.bytes_.size() + n.size() > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("dictionary names exceed 4 GiB");
    d.bytes_.append(n);
    d.ends_.push_back(static_cast<std::uint32_t>(d.bytes_.size()));
  }
  d.index_all();
  return d;
}

Dictionary Dictionary::from_packed(std::string bytes, std::vector<std::uint32_t> ends) {
  std::uint32_t previous = 0;
  for (const auto end : ends) {
    if (end < previous) throw std::invalid_argument("dictionary name ends are not ascending");
    previous = end;
  }
  if (previous != bytes.size()) throw std::invalid_argument("dictionary name ends do not span the name bytes");
  Dictionary d;
  d.bytes_ = std::move(bytes);
  d.ends_ = std::move(ends);
  d.index_all();
  return d;
}

}  // namespace explica::crf
