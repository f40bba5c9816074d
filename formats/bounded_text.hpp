#pragma once
// Bounds for the text inputs formats/ and crf/ read (label files, CRFsuite data, manifests): a
// line reader that stops at a maximum length instead of growing a string without end, and a
// scan that finds JSON nested deeper than a limit before nlohmann's parser builds it.
#include <cstddef>
#include <istream>
#include <string>
#include <string_view>

namespace explica::formats {

enum class LineRead { line, end, too_long };

// Reads up to '\n' (not stored) into `line`.  `end` when the stream had no more characters;
// `too_long` when the line holds more than max_bytes (the stream is left inside that line).
inline LineRead read_bounded_line(std::istream& in, std::string& line, std::size_t max_bytes) {
  line.clear();
  std::streambuf* buffer = in.rdbuf();
  if (!buffer || !in.good()) return LineRead::end;
  bool any = false;
  for (;;) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(any ? std::ios::eofbit : std::ios::eofbit | std::ios::failbit);
      return any ? LineRead::line : LineRead::end;
    }
    any = true;
    if (c == '\n') return LineRead::line;
    if (line.size() >= max_bytes) return LineRead::too_long;
    line.push_back(static_cast<char>(c));
  }
}

// The byte offset of the first '[' or '{' that opens a level deeper than max_depth (outside
// strings), or npos.  Malformed JSON is left for the parser to report.
inline std::size_t json_nesting_exceeds(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::string_view::npos;
}

}  // namespace explica::formats
