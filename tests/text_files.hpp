#pragma once
// Small text helpers many tests share: a file's bytes as a string, and how often a text occurs in
// another (log lines, warnings, records printed as JSON).  One definition here rather than one per
// test file.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace explica::test {

// The whole file, bytes as they are (binary mode); empty when it cannot be opened.
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Occurrences of `what` in `text`, overlapping ones counted.
inline std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

}  // namespace explica::test
