#pragma once
// Numbers written as text (stage parameters, command-line flags, dds:// query values,
// environment variables), read exactly: one rule for every reader, so that no reader of a number
// wraps "-1" into 2^64 - 1, truncates "1.5" into 1, skips leading spaces or takes "0x10".
//   - An integer is optional '-' then decimal digits, nothing before or after, within int64 (with
//     '-') or uint64 (without).
//   - A real is what std::from_chars reads in the general format, the whole text ("1e-5", "0.5";
//     not " 1", "1,5" or "0x1p3"); "inf" and "nan" are read and left to the caller's range check.
// Readers add the range and their own message (the parameter checker, catalog/parameter_spec;
// the dds:// options, endpoints/dds_endpoints).
#include <cstdint>
#include <optional>
#include <string_view>
#include <variant>

namespace explica::formats {

// A negative value comes back as int64, any other as uint64; nullopt when the text is no integer.
std::optional<std::variant<std::int64_t, std::uint64_t>> integer_from_text(std::string_view text);

// The text's value when it is a whole unsigned integer (no sign), else nullopt.
std::optional<std::uint64_t> unsigned_from_text(std::string_view text);

std::optional<double> real_from_text(std::string_view text);

}  // namespace explica::formats
