// Reading and writing IPC plan files; the line grammar is in LineReader below.
#include "planner/plan_file.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "formats/output_files.hpp"
#include "formats/text_file.hpp"

namespace explica::planner {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// One line of a plan file.  Grammar, as VAL and the IPC planners write it (';' starts a comment):
//   line  := [number ':'] step [ '[' number ']' ] { step [ '[' number ']' ] }  |  (blank)
//   step  := '(' name { name } ')'          names hold no '(' ')' ';' '[' ']' or whitespace
// A step ends on its own line; several steps on one line are read in order, as VAL does.
class LineReader {
 public:
  LineReader(std::string_view line, const std::string& file, std::size_t line_no)
      : line_(line), file_(file), line_no_(line_no) {}

  void read(std::vector<std::string>& steps) {
    for (std::size_t k = 0; k < line_.size(); ++k) {
      const auto u = static_cast<unsigned char>(line_[k]);
      if ((u < 0x20 && !is_blank(line_[k])) || u == 0x7f) {
        pos_ = k;
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", u);
        fail(std::string(u == 0 ? "NUL byte (" : "control byte (") + hex + ") in a plan file; the file is binary or damaged");
      }
    }
    skip_blanks();
    if (pos_ < line_.size() && line_[pos_] != '(') step_number();
    bool any = false;
    while (skip_blanks(), pos_ < line_.size()) {
      if (line_[pos_] != '(') {
        fail(any ? "unexpected text after the step: '" + std::string(line_.substr(pos_)) + "'"
                 : "expected a step '(action args...)', found '" + std::string(line_.substr(pos_)) + "'");
      }
      steps.push_back(step());
      any = true;
      skip_blanks();
      if (pos_ < line_.size() && line_[pos_] == '[') bracket();
    }
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw std::runtime_error(file_ + ":" + std::to_string(line_no_) + ":" + std::to_string(pos_ + 1) + ": " + message);
  }
  void skip_blanks() {
    while (pos_ < line_.size() && is_blank(line_[pos_])) ++pos_;
  }
  static bool name_char(char c) { return !(is_blank(c) || c == '(' || c == ')' || c == '[' || c == ']' || c == ';'); }

  // "12:", "0.000:" or "12" before the step.
  void step_number() {
    const std::size_t start = pos_;
    while (pos_ < line_.size() && (std::isdigit(static_cast<unsigned char>(line_[pos_])) || line_[pos_] == '.')) ++pos_;
    if (pos_ == start) fail("expected a step '(action args...)', found '" + std::string(line_.substr(start)) + "'");
    if (pos_ < line_.size() && line_[pos_] == ':') ++pos_;
    skip_blanks();
    if (pos_ >= line_.size() || line_[pos_] != '(') fail("expected a step '(action args...)' after the step number");
  }

  std::string step() {
    const std::size_t open = pos_++;
    std::string out = "(";
    for (;;) {
      skip_blanks();
      if (pos_ >= line_.size()) {
        pos_ = open;
        fail("missing ')' for the '(' of this step (a step is written on one line)");
      }
      const char c = line_[pos_];
      if (c == ')') break;
      if (c == '(') fail("unexpected '(' inside a step; a step is '(action args...)' without nested lists");
      if (!name_char(c)) fail(std::string("unexpected '") + c + "' inside a step");
      if (out.size() > 1) out += ' ';
      while (pos_ < line_.size() && name_char(line_[pos_]))
        out += static_cast<char>(std::tolower(static_cast<unsigned char>(line_[pos_++])));
    }
    if (out.size() == 1) {
      pos_ = open;
      fail("empty step '()'");
    }
    ++pos_;
    return out + ")";
  }

  // "[1]" or "[1.000]" after a step: a duration or cost, ignored as by VAL for classical plans.
  void bracket() {
    const std::size_t open = pos_++;
    while (pos_ < line_.size() && line_[pos_] != ']') {
      const char c = line_[pos_];
      if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || is_blank(c))) fail("expected a number in '[...]'");
      ++pos_;
    }
    if (pos_ >= line_.size()) {
      pos_ = open;
      fail("missing ']'");
    }
    ++pos_;
  }

  std::string_view line_;
  const std::string& file_;
  std::size_t line_no_;
  std::size_t pos_ = 0;
};

}  // namespace

namespace {

// "; cost = 12 (unit cost)" -> 12; anything else nullopt.
std::optional<std::int64_t> cost_comment(std::string_view comment) {
  std::size_t k = 0;
  auto blanks = [&] {
    while (k < comment.size() && is_blank(comment[k])) ++k;
  };
  blanks();
  if (comment.substr(k, 4) != "cost") return std::nullopt;
  k += 4;
  blanks();
  if (k >= comment.size() || comment[k] != '=') return std::nullopt;
  ++k;
  blanks();
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(comment.data() + k, comment.data() + comment.size(), value);
  if (ec != std::errc() || value < 0) return std::nullopt;
  k = static_cast<std::size_t>(end - comment.data());
  if (k < comment.size() && comment[k] == '.') {  // "12.000"
    ++k;
    while (k < comment.size() && comment[k] == '0') ++k;
    if (k < comment.size() && std::isdigit(static_cast<unsigned char>(comment[k]))) return std::nullopt;
  }
  return value;
}

}  // namespace

LocatedPlan parse_located_plan_text(std::string_view text, const std::string& file) {
  LocatedPlan plan;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.size() > kMaxPlanLineBytes)
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": line of " + std::to_string(line.size()) +
                               " bytes is longer than the limit of " + std::to_string(kMaxPlanLineBytes));
    if (auto c = line.find(';'); c != std::string_view::npos) {
      if (!plan.cost) {
        std::string lower(line.substr(c + 1));
        for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if ((plan.cost = cost_comment(lower))) plan.cost_line = line_no;
      }
      line = line.substr(0, c);
    }
    LineReader(line, file, line_no).read(plan.steps);
    plan.step_lines.resize(plan.steps.size(), line_no);
  }
  plan.lines = line_no;
  return plan;
}

std::vector<std::string> parse_plan_text(std::string_view text, const std::string& file) {
  return parse_located_plan_text(text, file).steps;
}

std::vector<std::string> read_plan_file(const std::string& path) {
  return parse_plan_text(formats::read_text_file(path, "plan file"), path);
}

std::string format_plan_text(const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost) {
  std::string out;
  for (const auto& s : steps) out += s + "\n";
  out += "; cost = " + std::to_string(cost) + (unit_cost ? " (unit cost)\n" : " (general cost)\n");
  return out;
}

// Replaced, never written in place (formats/output_files.hpp: the path may be a hard link to a
// cache object).
void write_plan_file(const std::string& path, const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost) {
  try {
    formats::replace_file(path, format_plan_text(steps, cost, unit_cost));
  } catch (const formats::OutputFileError& e) {
    throw std::runtime_error(std::string(e.what()) + " (plan file)");
  }
}

}  // namespace explica::planner
