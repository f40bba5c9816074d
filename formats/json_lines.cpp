// Torn last lines of append-only JSON Lines files (json_lines.hpp).
#include "formats/json_lines.hpp"

#include <nlohmann/json.hpp>

namespace explica::formats {

JsonLinesText split_json_lines(std::string_view text) {
  JsonLinesText out;
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string_view::npos; begin = end + 1)
    out.lines.emplace_back(text.substr(begin, end - begin));
  out.kept_bytes = begin;
  if (begin < text.size()) {
    const std::string_view rest = text.substr(begin);
    if (nlohmann::json::accept(rest) && nlohmann::json::parse(rest).is_object()) {
      out.lines.emplace_back(rest);
      out.kept_bytes = text.size();
      out.missing_newline = true;
    } else {
      out.torn_bytes = rest.size();
    }
  }
  return out;
}

std::string torn_line_warning(const std::string& file, const JsonLinesText& text) {
  if (text.torn_bytes == 0) return {};
  return file + ": line " + std::to_string(text.lines.size() + 1) + " is torn (" + std::to_string(text.torn_bytes) +
         " bytes without a newline, left by an interrupted append): dropped";
}

}  // namespace explica::formats
