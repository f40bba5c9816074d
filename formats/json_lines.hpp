#pragma once
// The one rule for the append-only JSON Lines files explica keeps (a pipeline's history
// OUT/.explica/log/NAME.jsonl, the labeling server's journal and label file), after a crash
// during an append (issue 24):
//   - a last line without its newline that is not a whole JSON object is a torn write, never
//     acknowledged: it is dropped, with a warning naming the file, and the next append starts
//     where it began (the file is cut back to its last newline, so the next line is clean);
//   - a last line without its newline that is a whole JSON object (a file written by hand, or
//     by a tool that leaves no final newline) is kept, and the next append writes the newline
//     first (no proper prefix of a JSON object is one, so a torn write is never mistaken for it);
//   - damage on any other line is the reader's error, with file:line.
// Decided: cut the torn tail rather than write a newline after it, since a newline would turn
// the fragment into a damaged line in the middle of the file, which is an error on every later
// read.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace explica::formats {

struct JsonLinesText {
  std::vector<std::string> lines;  // every line to read, without '\n'; lines[k] is line k + 1
  std::size_t kept_bytes = 0;      // the bytes those lines cover; what follows is the torn tail
  std::size_t torn_bytes = 0;      // the torn tail's length (0: none)
  bool missing_newline = false;    // the last line is kept but has no '\n' (append one first)
};

JsonLinesText split_json_lines(std::string_view text);

// "FILE: line N is torn (B bytes without a newline, left by an interrupted append): dropped".
std::string torn_line_warning(const std::string& file, const JsonLinesText& text);

}  // namespace explica::formats
