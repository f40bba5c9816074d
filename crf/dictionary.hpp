#pragma once
// A bijection between strings (attribute names, labels) and dense ids 0..size-1, in order of
// first insertion, so that the same data always gets the same ids.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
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
  static Dictionary from_names(std::vector<std::string> names);  // throws on duplicates

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const;
  };
  std::vector<std::string> names_;
  std::unordered_map<std::string, std::uint32_t, Hash, std::equal_to<>> ids_;
};

}  // namespace explica::crf
