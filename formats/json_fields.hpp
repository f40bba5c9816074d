#pragma once
// Exact JSON types for every JSON explica reads (labeling requests, label files, dataset
// manifests, history lines, run-cache entries, the stat cache, key-folder registries): one set
// of typed accessors, so that no reader truncates, wraps or converts on its own.
//
// The rules (issue 24):
//   - Where an integer is meant, only a JSON integer is accepted: 1.5 is refused, and so is
//     2.0 (decided: a real is never an integer, whatever its value; every integer explica
//     writes is written without a fraction, so only a hand edit or a foreign tool writes 2.0,
//     and refusing it keeps the rule one sentence long).  The integer must also fit the field's
//     range (no wrap of -1 into 2^64 - 1, no 2^40 into an int).
//   - Where a string is meant, only a JSON string; a number, a list or null is refused.
//   - Where a number is meant (seconds), any JSON number.
//   - Text must be UTF-8 (RFC 3629, as nlohmann checks it): parse_json_text finds the first
//     ill-formed byte before parsing and names the field whose string holds it.
// Every refusal is a JsonFieldError whose message starts with the reader's `where` (a
// "FILE:LINE: " or "request body: ") and names the field by its path ("steps.model.stage",
// "current[1]") and what was found ("found the real 1.5", "found a string").  Readers turn it
// into their own error type (LabelFileError, a 400 ServiceError, SecurityError, ...), or treat
// the entry as absent where the file is only a cache.
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace explica::formats {

class JsonFieldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The byte offset of the first byte of `text` that is not well-formed UTF-8, or npos.
std::size_t first_invalid_utf8(std::string_view text);

// Parses one JSON text (a file, a line, a request body).  Refuses, with `where` first in the
// message: ill-formed UTF-8 ("field 'annotator': not valid UTF-8 (byte 15 is 0xFF)"), nesting
// deeper than max_depth, and anything nlohmann does not parse: "WHERE not JSON: line 3, column
// 7: syntax error while parsing object - ..." (json_error_text of its exception: the place and
// the reason, never its bare "[json.exception.parse_error.101] ..." form).
nlohmann::json parse_json_text(std::string_view text, const std::string& where, std::size_t max_depth = 64);
nlohmann::ordered_json parse_ordered_json_text(std::string_view text, const std::string& where,
                                               std::size_t max_depth = 64);

// An nlohmann exception's message without its "[json.exception.KIND.N] " tag and, for a parse
// error, as "line L, column C: REASON".  For readers that add their file's name before it.
std::string json_error_text(const nlohmann::json::exception& e);

namespace json_fields_detail {
std::string found(const nlohmann::json& value);
std::string found(const nlohmann::ordered_json& value);
}  // namespace json_fields_detail

// "the real 1.5", "the integer -3", "a string", "a list", "an object", "null", "true".
template <class J>
std::string json_found(const J& value) {
  return json_fields_detail::found(value);
}

// Value-level checks; `name` is the whole description used in the message ("FILE:3: field 'x'").
template <class J>
std::int64_t json_integer(const J& v, const std::string& name, std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                          std::int64_t max = std::numeric_limits<std::int64_t>::max()) {
  auto refuse = [&](const std::string& why) {
    throw JsonFieldError(name + " must be " + why + ", found " + json_found(v));
  };
  const std::string range = "an integer from " + std::to_string(min) + " to " + std::to_string(max);
  if (v.is_number_unsigned()) {
    const auto u = v.template get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) || static_cast<std::int64_t>(u) > max ||
        static_cast<std::int64_t>(u) < min)
      refuse(range);
    return static_cast<std::int64_t>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.template get<std::int64_t>();
    if (i < min || i > max) refuse(range);
    return i;
  }
  refuse(min == 0 ? "a whole number (an integer >= 0, written without a fraction)"
                  : "an integer (written without a fraction)");
  return 0;
}

template <class J>
std::uint64_t json_unsigned(const J& v, const std::string& name,
                            std::uint64_t max = std::numeric_limits<std::uint64_t>::max()) {
  if (v.is_number_unsigned()) {
    const auto u = v.template get<std::uint64_t>();
    if (u > max)
      throw JsonFieldError(name + " must be a whole number at most " + std::to_string(max) + ", found " + json_found(v));
    return u;
  }
  if (v.is_number_integer() && v.template get<std::int64_t>() >= 0) return v.template get<std::uint64_t>();
  throw JsonFieldError(name + " must be a whole number (an integer >= 0, written without a fraction), found " +
                       json_found(v));
}

template <class J>
double json_number(const J& v, const std::string& name) {
  if (!v.is_number()) throw JsonFieldError(name + " must be a number, found " + json_found(v));
  return v.template get<double>();
}

template <class J>
const std::string& json_string(const J& v, const std::string& name) {
  if (!v.is_string()) throw JsonFieldError(name + " must be a string, found " + json_found(v));
  return v.template get_ref<const std::string&>();
}

template <class J>
bool json_boolean(const J& v, const std::string& name) {
  if (!v.is_boolean()) throw JsonFieldError(name + " must be true or false, found " + json_found(v));
  return v.template get<bool>();
}

// The fields of one JSON object, each read with its exact type.  `where` starts every message
// ("labels.jsonl:3: "); `path` is this object's place in the document ("steps.model."), so
// messages name "field 'steps.model.stage_version'".
template <class J>
class JsonFields {
 public:
  JsonFields(const J& value, std::string where, std::string path = "")
      : value_(value), where_(std::move(where)), path_(std::move(path)) {
    if (!value.is_object())
      throw JsonFieldError(where_ + (path_.empty() ? std::string("expected a JSON object")
                                                   : "field '" + path_.substr(0, path_.size() - 1) + "' must be an object") +
                           ", found " + json_found(value));
  }

  const J& json() const { return value_; }
  bool has(std::string_view key) const { return value_.find(std::string(key)) != value_.end(); }
  const J* find(std::string_view key) const {
    const auto it = value_.find(std::string(key));
    return it == value_.end() ? nullptr : &*it;
  }
  // The field's value of any type; refused when missing.
  const J& at(std::string_view key) const {
    const J* v = find(key);
    if (!v) throw JsonFieldError(where_ + "missing field '" + path_ + std::string(key) + "'");
    return *v;
  }
  std::string name(std::string_view key) const { return where_ + "field '" + path_ + std::string(key) + "'"; }

  std::string string(std::string_view key) const { return json_string(at(key), name(key)); }
  std::string string_or(std::string_view key, std::string fallback) const {
    const J* v = find(key);
    return v ? json_string(*v, name(key)) : fallback;
  }
  std::int64_t integer(std::string_view key, std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                       std::int64_t max = std::numeric_limits<std::int64_t>::max()) const {
    return json_integer(at(key), name(key), min, max);
  }
  int int_field(std::string_view key, int min = std::numeric_limits<int>::min(),
                int max = std::numeric_limits<int>::max()) const {
    return static_cast<int>(integer(key, min, max));
  }
  std::uint64_t unsigned_integer(std::string_view key, std::uint64_t max = std::numeric_limits<std::uint64_t>::max()) const {
    return json_unsigned(at(key), name(key), max);
  }
  std::uint64_t unsigned_or(std::string_view key, std::uint64_t fallback) const {
    const J* v = find(key);
    return v ? json_unsigned(*v, name(key)) : fallback;
  }
  double number_or(std::string_view key, double fallback) const {
    const J* v = find(key);
    return v ? json_number(*v, name(key)) : fallback;
  }
  bool boolean(std::string_view key) const { return json_boolean(at(key), name(key)); }
  // A list of strings: each element must be a string ("field 'current[1]' must be a string").
  std::vector<std::string> strings(std::string_view key) const {
    const J& v = at(key);
    if (!v.is_array()) throw JsonFieldError(name(key) + " must be a list of strings, found " + json_found(v));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(json_string(v[i], where_ + "field '" + path_ + std::string(key) + "[" + std::to_string(i) + "]'"));
    return out;
  }
  std::vector<std::string> strings_or_empty(std::string_view key) const {
    return has(key) ? strings(key) : std::vector<std::string>{};
  }
  // A nested object, its messages naming "PATH.KEY.FIELD".
  JsonFields object(std::string_view key) const { return JsonFields(at(key), where_, path_ + std::string(key) + "."); }
  // The element `index` of list field `key`, an object.
  JsonFields element(std::string_view key, std::size_t index) const {
    return JsonFields(at(key).at(index), where_, path_ + std::string(key) + "[" + std::to_string(index) + "].");
  }
  // A list field: refused when not a list.
  const J& list(std::string_view key) const {
    const J& v = at(key);
    if (!v.is_array()) throw JsonFieldError(name(key) + " must be a list, found " + json_found(v));
    return v;
  }

 private:
  const J& value_;
  std::string where_, path_;
};

}  // namespace explica::formats
