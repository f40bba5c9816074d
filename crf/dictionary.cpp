#include "crf/dictionary.hpp"

#include <stdexcept>

#include "formats/content_hash.hpp"

namespace explica::crf {

std::size_t Dictionary::Hash::operator()(std::string_view s) const {
  return static_cast<std::size_t>(formats::hash64(s));
}

std::uint32_t Dictionary::intern(std::string_view name) {
  if (auto it = ids_.find(name); it != ids_.end()) return it->second;
  const auto id = static_cast<std::uint32_t>(names_.size());
  names_.emplace_back(name);
  ids_.emplace(names_.back(), id);
  return id;
}

std::optional<std::uint32_t> Dictionary::find(std::string_view name) const {
  if (auto it = ids_.find(name); it != ids_.end()) return it->second;
  return std::nullopt;
}

void Dictionary::reserve(std::size_t n) {
  names_.reserve(n);
  ids_.reserve(n);
}

Dictionary Dictionary::from_names(std::vector<std::string> names) {
  Dictionary d;
  d.ids_.reserve(names.size());
  for (std::uint32_t i = 0; i < names.size(); ++i)
    if (!d.ids_.emplace(names[i], i).second) throw std::invalid_argument("duplicate name in a dictionary: " + names[i]);
  d.names_ = std::move(names);
  return d;
}

}  // namespace explica::crf
