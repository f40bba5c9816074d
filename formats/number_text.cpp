// Numbers as text, read exactly (number_text.hpp).
#include "formats/number_text.hpp"

#include <charconv>
#include <system_error>

namespace explica::formats {

std::optional<std::variant<std::int64_t, std::uint64_t>> integer_from_text(std::string_view text) {
  if (text.empty()) return std::nullopt;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (text[0] == '-') {
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || end != last) return std::nullopt;
    return v;
  }
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || end != last) return std::nullopt;
  return v;
}

std::optional<std::uint64_t> unsigned_from_text(std::string_view text) {
  const auto v = integer_from_text(text);
  if (!v || !std::holds_alternative<std::uint64_t>(*v)) return std::nullopt;
  return std::get<std::uint64_t>(*v);
}

std::optional<double> real_from_text(std::string_view text) {
  if (text.empty()) return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

}  // namespace explica::formats
