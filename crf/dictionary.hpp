#pragma once
// A bijection between strings (attribute names, labels) and dense ids 0..size-1, in order of
// first insertion, so that the same data always gets the same ids.
//
// Lookups are on the tagging hot path (every attribute of every item) and a model's
// dictionary is rebuilt at every load, so the layout is chosen for both:
//   - the names live in one byte buffer with an end offset per id (one allocation for all of
//     them, instead of one per name: loading CoNLL-2000's 335,674 names was malloc-bound);
//   - the index is an open-addressing table of 8-byte slots (id, 32 bits of the name's XXH3
//     hash), at most 3/4 full, so a probe reads one cache line and compares the bytes of a
//     name only when its hash tag matches.  Lookups are exact.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace explica::crf {

class Dictionary {
 public:
  static constexpr std::uint32_t kUnknown = 0xffffffffu;

  // The id of `name`, adding it when new.
  std::uint32_t intern(std::string_view name);
  // The id of `name`, or nullopt when it was never added.
  std::optional<std::uint32_t> find(std::string_view name) const;
  // ids[i] = the id of names[i], or kUnknown.  Faster than one find() per name: all the table
  // lines are requested before the first is compared.
  void find_all(std::span<const std::string_view> names, std::span<std::uint32_t> ids) const;

  std::string_view name(std::uint32_t id) const {
    const std::uint32_t begin = id == 0 ? 0 : ends_[id - 1];
    return std::string_view(bytes_).substr(begin, ends_[id] - begin);
  }
  std::size_t size() const { return ends_.size(); }
  std::vector<std::string> names() const;
  // The packed form: every name's bytes in id order, and where each one ends.
  const std::string& packed_names() const { return bytes_; }
  const std::vector<std::uint32_t>& name_ends() const { return ends_; }

  void reserve(std::size_t names, std::size_t bytes = 0);
  // Both throw std::invalid_argument on a duplicate name (or, for from_packed, ends that are
  // not ascending or do not span the bytes).
  static Dictionary from_names(const std::vector<std::string>& names);
  static Dictionary from_packed(std::string bytes, std::vector<std::uint32_t> ends);

 private:
  struct Slot {
    std::uint32_t id = kUnknown;
    std::uint32_t tag = 0;
  };
  static std::uint64_t hash_of(std::string_view name);
  static std::uint32_t tag_of(std::uint64_t hash) { return static_cast<std::uint32_t>(hash >> 32); }
  // The slot holding `name`, or the empty slot where it would go.
  std::size_t probe(std::string_view name, std::uint64_t hash) const;
  void grow(std::size_t capacity);
  void index_all();  // builds slots_ for bytes_/ends_; throws on a duplicate
  std::string bytes_;
  std::vector<std::uint32_t> ends_;
  std::vector<Slot> slots_;  // size a power of two, at most 3/4 full
};

}  // namespace explica::crf
