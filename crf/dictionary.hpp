#pragma once
// A bijection between strings (attribute names, labels) and dense ids 0..size-1, in order of
// first insertion, so that the same data always gets the same ids.
//
// Lookups are on the tagging hot path (every attribute of every item), so the index is an
// open-addressing table of (64-bit hash, id) pairs beside the names: one probe is usually one
// cache line plus the string compare, and the names are stored once.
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
  struct Slot {
    std::uint64_t hash = 0;
    std::uint32_t id = kEmpty;
  };
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  // The slot holding `name`, or the empty slot where it would go.
  std::size_t probe(std::string_view name, std::uint64_t hash) const;
  void grow(std::size_t capacity);
  std::vector<std::string> names_;
  std::vector<Slot> slots_;  // size a power of two, at most half full
};

}  // namespace explica::crf
