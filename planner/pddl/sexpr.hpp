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

// Parses exactly one top-level list (comments `;` to end of line are skipped).
SExpr parse_sexpr(std::string_view text, const std::string& file);

}  // namespace explica::planner
