#include "planner/plan_file.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "planner/task.hpp"

namespace explica::planner {

std::vector<std::string> parse_plan_text(std::string_view text, const std::string& file) {
  std::vector<std::string> steps;
  std::size_t line_no = 0, pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (auto c = line.find(';'); c != std::string_view::npos) line = line.substr(0, c);
    std::size_t open = line.find('(');
    if (open == std::string_view::npos) {
      for (char ch : line)
        if (!std::isspace(static_cast<unsigned char>(ch)))
          throw std::runtime_error(file + ":" + std::to_string(line_no) + ": expected a step '(action args...)', found '" +
                                   std::string(line) + "'");
      if (end == text.size()) break;
      continue;
    }
    // Anything before '(' must be a step number "12:" or "0.000:".
    for (char ch : line.substr(0, open))
      if (!(std::isdigit(static_cast<unsigned char>(ch)) || ch == '.' || ch == ':' || std::isspace(static_cast<unsigned char>(ch))))
        throw std::runtime_error(file + ":" + std::to_string(line_no) + ": unexpected text before '(' in '" +
                                 std::string(line) + "'");
    std::size_t close = line.find(')', open);
    if (close == std::string_view::npos)
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": missing ')' in '" + std::string(line) + "'");
    std::string step = Task::normalize_name(line.substr(open, close - open + 1));
    if (step == "()") throw std::runtime_error(file + ":" + std::to_string(line_no) + ": empty step '()'");
    steps.push_back(std::move(step));
    if (end == text.size()) break;
  }
  return steps;
}

std::vector<std::string> read_plan_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read plan file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_plan_text(ss.str(), path);
}

std::string format_plan_text(const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost) {
  std::string out;
  for (const auto& s : steps) out += s + "\n";
  out += "; cost = " + std::to_string(cost) + (unit_cost ? " (unit cost)\n" : " (general cost)\n");
  return out;
}

void write_plan_file(const std::string& path, const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot write plan file");
  out << format_plan_text(steps, cost, unit_cost);
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace explica::planner
