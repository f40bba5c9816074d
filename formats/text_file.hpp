#pragma once
// Reading a user's text file (PDDL domain or problem, plan file, JSON) with the reason it failed:
// "FILE: is a folder", "FILE: cannot read: No such file or directory" (strerror of the call
// that failed), "FILE: larger than 64 MB ...".  The size bound keeps a device or a fifo
// (/dev/zero) from growing a buffer until memory runs out.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace explica::formats {

// A file that cannot be read; what() is "FILE: reason".
class TextFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Largest text file read by default: 64 MiB.  The biggest IPC problem files are a few MB; the
// parser's tree holds tens of bytes per byte of input, so this also bounds its memory.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{64} << 20;

// The whole file.  `what` names it in the size message ("PDDL file", "plan file").
std::string read_text_file(const std::string& path, const char* what, std::size_t max_bytes = kMaxTextFileBytes);

}  // namespace explica::formats
