#pragma once
// A bijection between strings (attribute names, labels) and dense ids 0..size-1, in order of
// first insertion, so that the same data always gets the same ids.
//
// Lookups are on the tagging hot path (every attribute of every item), so the index is an
// open-addressing table of (128-bit XXH3 hash, id) slots beside the names, and a name is known
// by its 128-bit hash: a probe touches one cache line and never the string itself.  Two names
// with the same 128-bit hash (odds ~n^2 / 2^129, the same odds the project accepts for its
// content hashes) would share an id; nothing else is approximate.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace explica::crf {

class Dictionary {
 public:
  // The id of `name`, adding it when new.
  std::uint32_t intern(std::string_view name);
  // The id of `name`, or nullopt when it was never added.
  std::optional<std::uint32_t> find(std::string_view name) const;
  const std::string& name(std::uint32_t id) const { return names_[id]; }
  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  void reserve(std::size_t n);
  static Dictionary from_names(std::vector<std::string> names);  // throws std::invalid_argument on duplicates

 private:
  struct Hash128 {
    std::uint64_t low = 0, high = 0;
    bool operator==(const Hash128&) const = default;
  };
  struct Slot {
    Hash128 hash;
    std::uint32_t id = kEmpty;
  };
  static Hash128 hash_of(std::string_view name);
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  // The slot holding `name`, or the empty slot where it would go.
  std::size_t probe(const Hash128& hash) const;
  void grow(std::size_t capacity);
  std::vector<std::string> names_;
  std::vector<Slot> slots_;  // size a power of two, at most half full
};

}  // namespace explica::crf
