#pragma once
// What every fuzz target shares: a per-process scratch file for readers that only take a path,
// splitting one input into parts, and the rule for exceptions.
//
// The rule: a reader that reports bad input by throwing (its own error type, or any
// std::exception, which the explica binary turns into exit 2 with the message) has done its
// job; that is the expected outcome of most fuzz inputs.  Findings are what a user would see as
// a crash: sanitizer reports, aborts, leaks, timeouts, running out of memory.  std::bad_alloc is
// rethrown so that an unbounded allocation counts as a finding, not as a clean error.
//
// EXPLICA_FUZZ_STRICT=1 in the environment also aborts on an exception that is not one of the
// target's documented error types (a bare std::out_of_range from a container, a JSON library
// type_error): such a message names no file:line or parameter.  Off by default.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>
#include <string_view>
#include <vector>

namespace explica::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Parts of `text` between lines that are exactly `separator` (e.g. "=====").
inline std::vector<std::string_view> split_parts(std::string_view text, std::string_view separator,
                                                 std::size_t max_parts) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (parts.size() + 1 < max_parts) {
    std::size_t at = text.find(separator, start);
    while (at != std::string_view::npos) {
      const bool line_start = at == 0 || text[at - 1] == '\n';
      const std::size_t end = at + separator.size();
      const bool line_end = end == text.size() || text[end] == '\n';
      if (line_start && line_end) break;
      at = text.find(separator, at + 1);
    }
    if (at == std::string_view::npos) break;
    parts.push_back(text.substr(start, at - start));
    start = std::min(text.size(), at + separator.size() + 1);
  }
  parts.push_back(text.substr(start));
  return parts;
}

// A file under the temporary directory named after this process, removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& suffix)
      : path_(std::filesystem::temp_directory_path() /
              ("explica-fuzz-" + std::to_string(::getpid()) + "-" + suffix)) {}
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::filesystem::path& write(std::string_view bytes) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", path_.c_str());
      std::abort();
    }
    return path_;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline bool strict() {
  static const bool on = [] {
    const char* v = std::getenv("EXPLICA_FUZZ_STRICT");
    return v && *v && std::string_view(v) != "0";
  }();
  return on;
}

// Call from `catch (const std::exception& e)` after the target's own error types were caught.
inline void other_exception(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) throw;  // unbounded allocation: a finding
  if (strict()) {
    std::fprintf(stderr, "fuzz: exception of an undocumented type: %s\n", e.what());
    std::abort();
  }
}

}  // namespace explica::fuzz
