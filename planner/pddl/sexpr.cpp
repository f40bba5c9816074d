#include "planner/pddl/sexpr.hpp"

#include <cctype>
#include <cstdio>

namespace explica::planner {

std::string SourceLocation::str() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

PddlError::PddlError(const SourceLocation& where, const std::string& message)
    : std::runtime_error(where.str() + ": " + message), where_(where), message_(message) {}

std::string_view SExpr::head() const {
  if (!is_list || items.empty() || items.front().is_list) return {};
  return items.front().atom;
}

namespace {

class Reader {
 public:
  Reader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  SExpr read_document() {
    if (text_.size() > kMaxPddlTextBytes)
      fail("PDDL text of " + std::to_string(text_.size()) + " bytes is larger than the limit of " +
           std::to_string(kMaxPddlTextBytes >> 20) + " MB");
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte order mark, as editors on Windows write
    skip_space();
    if (at_end()) fail("expected '(' to start a PDDL definition, found end of file");
    if (peek() != '(') fail(std::string("expected '(' to start a PDDL definition, found '") + peek() + "'");
    SExpr root = read_expr();
    skip_space();
    if (!at_end()) fail("unexpected text after the closing ')' of the definition");
    return root;
  }

 private:
  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }
  [[noreturn]] void fail(const std::string& message) const { throw PddlError({file_, line_, column_}, message); }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

  // A control byte that is not whitespace, a NUL above all, is an error where it stands.
  void check_byte(char c) const {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) return;
    if (is_space(c)) return;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", u);
    fail(std::string(u == 0 ? "NUL byte (" : "control byte (") + hex +
         ") in PDDL text; the file is binary or damaged, or not PDDL");
  }

  void skip_space() {
    while (!at_end()) {
      char c = peek();
      check_byte(c);
      if (c == ';') {
        while (!at_end() && peek() != '\n') {
          check_byte(peek());
          advance();
        }
      } else if (is_space(c)) {
        advance();
      } else {
        return;
      }
    }
  }

  SExpr read_expr() {
    SExpr e;
    e.line = line_;
    e.column = column_;
    if (peek() == '(') {
      // Bounded recursion: see kMaxPddlNesting.
      if (depth_ >= kMaxPddlNesting) fail("nesting deeper than " + std::to_string(kMaxPddlNesting) + " levels");
      ++depth_;
      e.is_list = true;
      advance();
      for (;;) {
        skip_space();
        if (at_end()) throw PddlError({file_, e.line, e.column}, "unbalanced '(': no matching ')' before end of file");
        if (peek() == ')') {
          advance();
          --depth_;
          return e;
        }
        e.items.push_back(read_expr());
      }
    }
    if (peek() == ')') fail("unexpected ')'");
    while (!at_end()) {
      char c = peek();
      if (c == '(' || c == ')' || c == ';' || is_space(c)) break;
      // A variable starts a new token: no PDDL name holds '?', and published domains write
      // "(aircraft?a)" (IPC 2002 Zenotravel), which FF and Fast Downward read as (aircraft ?a).
      if (c == '?' && !e.atom.empty()) break;
      check_byte(c);
      if (e.atom.size() >= kMaxPddlTokenLength)
        throw PddlError({file_, e.line, e.column}, "name longer than " + std::to_string(kMaxPddlTokenLength) + " characters");
      e.atom.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
      advance();
    }
    return e;
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
  int depth_ = 0;  // lists open around the reading position
};

}  // namespace

SExpr parse_sexpr(std::string_view text, const std::string& file) { return Reader(text, file).read_document(); }

}  // namespace explica::planner
