// Exact JSON types and UTF-8 checked parsing (json_fields.hpp).
#include "formats/json_fields.hpp"

#include <cstdio>

#include "formats/bounded_text.hpp"

namespace explica::formats {
namespace {

// The length of the well-formed UTF-8 sequence at text[i], or 0 when it is ill-formed
// (RFC 3629 table 3-7: no overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t utf8_sequence(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c == 0xE0) n = 3, lo = 0xA0;
  else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) n = 3;
  else if (c == 0xED) n = 3, hi = 0x9F;
  else if (c == 0xF0) n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3) n = 4;
  else if (c == 0xF4) n = 4, hi = 0x8F;
  else return 0;
  if (i + n > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  return n;
}

// A noncharacter (U+FDD0): valid UTF-8 that no explica input uses, put where the first
// ill-formed byte was so the parsed tree shows which string held it.
constexpr std::string_view kMarker = "\xEF\xB7\x90";

template <class J>
bool find_marker(const J& value, const std::string& path, std::string& where, bool& in_key) {
  if (value.is_string()) {
    if (value.template get_ref<const std::string&>().find(kMarker) == std::string::npos) return false;
    where = path;
    return true;
  }
  if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i)
      if (find_marker(value[i], path + "[" + std::to_string(i) + "]", where, in_key)) return true;
  } else if (value.is_object()) {
    for (const auto& [key, element] : value.items()) {
      if (key.find(kMarker) != std::string::npos) {
        where = path;
        in_key = true;
        return true;
      }
      if (find_marker(element, path.empty() ? key : path + "." + key, where, in_key)) return true;
    }
  }
  return false;
}

template <class J>
J parse_checked(std::string_view text, const std::string& where, std::size_t max_depth) {
  const std::size_t bad = first_invalid_utf8(text);
  if (bad != std::string_view::npos) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(text[bad])));
    const std::string problem = "not valid UTF-8 (byte " + std::to_string(bad) + " is " + byte + ")";
    std::string copy(text.substr(0, bad));
    copy += kMarker;
    for (std::size_t i = bad + 1; i < text.size();) {
      const std::size_t n = utf8_sequence(text, i);
      if (n == 0) {
        copy += '?';
        ++i;
      } else {
        copy.append(text.substr(i, n));
        i += n;
      }
    }
    if (json_nesting_exceeds(copy, max_depth) != std::string_view::npos) throw JsonFieldError(where + problem);
    const J tree = J::parse(copy, nullptr, false);
    std::string path;
    bool in_key = false;
    if (!tree.is_discarded() && find_marker(tree, "", path, in_key)) {
      if (in_key) throw JsonFieldError(where + (path.empty() ? "a key" : "a key of '" + path + "'") + " is " + problem);
      throw JsonFieldError(where + "field '" + path + "': " + problem);
    }
    throw JsonFieldError(where + problem);
  }
  const std::size_t deep = json_nesting_exceeds(text, max_depth);
  if (deep != std::string_view::npos)
    throw JsonFieldError(where + "JSON nested deeper than " + std::to_string(max_depth) + " levels (at byte " +
                         std::to_string(deep) + ")");
  try {
    return J::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1E999
    throw JsonFieldError(where + "not JSON: " + json_error_text(e));
  }
}

template <class J>
std::string describe(const J& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return v.template get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return "the integer " + v.dump();
    case nlohmann::json::value_t::number_float: return "the real " + v.dump();
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "a list";
    case nlohmann::json::value_t::object: return "an object";
    default: return v.type_name();
  }
}

}  // namespace

std::string json_error_text(const nlohmann::json::exception& e) {
  std::string m = e.what();
  if (m.rfind("[json.exception.", 0) == 0)
    if (const auto close = m.find("] "); close != std::string::npos) m.erase(0, close + 2);
  for (const char* prefix : {"parse error at ", "parse error: "})
    if (m.rfind(prefix, 0) == 0) {
      m.erase(0, std::char_traits<char>::length(prefix));
      break;
    }
  return m;
}

std::size_t first_invalid_utf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_sequence(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

nlohmann::json parse_json_text(std::string_view text, const std::string& where, std::size_t max_depth) {
  return parse_checked<nlohmann::json>(text, where, max_depth);
}

nlohmann::ordered_json parse_ordered_json_text(std::string_view text, const std::string& where, std::size_t max_depth) {
  return parse_checked<nlohmann::ordered_json>(text, where, max_depth);
}

namespace json_fields_detail {
std::string found(const nlohmann::json& value) { return describe(value); }
std::string found(const nlohmann::ordered_json& value) { return describe(value); }
}  // namespace json_fields_detail

}  // namespace explica::formats
