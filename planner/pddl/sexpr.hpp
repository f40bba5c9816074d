#pragma once
// S-expressions with source locations: the layer under the PDDL parser.  Names are lower-cased
// here once, because PDDL is case-insensitive and every later comparison can then be exact.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace explica::planner {

struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;  // "file:line:column"
};

// Every PDDL front-end error: what() is "file:line:column: message".
class PddlError : public std::runtime_error {
 public:
  PddlError(const SourceLocation& where, const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

struct SExpr {
  bool is_list = false;
  std::string atom;  // lower-cased token when !is_list
  std::vector<SExpr> items;
  int line = 0;
  int column = 0;

  bool is_atom(std::string_view word) const { return !is_list && atom == word; }
  // First item's atom when this is a list starting with an atom ("and", ":action", ...), else "".
  std::string_view head() const;
};

// Bounds of the reader, each an error with file:line:column when exceeded.  The reader and every
// parser above it (conditions, effects, goals) recurse once per level of nesting, and so does the
// destructor of SExpr: the nesting bound is what keeps a hostile file from overflowing the stack.
// Real PDDL nests less than 20 deep; names are short.
inline constexpr int kMaxPddlNesting = 256;
inline constexpr std::size_t kMaxPddlTokenLength = 4096;
inline constexpr std::size_t kMaxPddlTextBytes = std::size_t{64} << 20;  // also keeps line/column in int

// Parses exactly one top-level list (comments `;` to end of line are skipped).  Whitespace is
// space, tab, CR, LF, FF, VT; any other byte below 0x20 and DEL (0x7f), a NUL above all, is an
// error wherever it appears, comments included: such a file is binary or damaged, not PDDL.
SExpr parse_sexpr(std::string_view text, const std::string& file);

}  // namespace explica::planner
