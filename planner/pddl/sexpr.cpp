#include "planner/pddl/sexpr.hpp"

#include <cctype>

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

// Lists nest this deep at most.  Real PDDL nests a few levels; the reader recurses once per
// level, so a file of many '(' would otherwise overflow the stack instead of being refused.
constexpr int kMaxNesting = 1000;

class Reader {
 public:
  Reader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  SExpr read_document() {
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

  void skip_space() {
    while (!at_end()) {
      char c = peek();
      if (c == ';') {
        while (!at_end() && peek() != '\n') advance();
      } else if (std::isspace(static_cast<unsigned char>(c))) {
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
      if (++depth_ > kMaxNesting)
        fail("lists nested more than " + std::to_string(kMaxNesting) + " levels deep");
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
      if (c == '(' || c == ')' || c == ';' || std::isspace(static_cast<unsigned char>(c))) break;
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
  int depth_ = 0;
};

}  // namespace

SExpr parse_sexpr(std::string_view text, const std::string& file) { return Reader(text, file).read_document(); }

}  // namespace explica::planner
