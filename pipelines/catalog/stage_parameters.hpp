#pragma once
// Reads a stage's parameters from its JSON object with defaults, and refuses keys that no one
// read: a misspelt parameter in a pipeline is an error, not a silently ignored setting.  Given
// the stage's declared parameters (parameter_spec.hpp), every value is checked for type and
// range when the object is made, before the stage does any work.
#include <charconv>
#include <optional>
#include <stdexcept>
#include <set>
#include <string>

#include "formats/json_view.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/catalog/parameter_spec.hpp"

namespace explica::pipelines {

// The declared parameter `name` of stage kind `kind` (stage_catalog.hpp).
const ParameterSpec& stage_parameter(const std::string& kind, const std::string& name);

class StageParameters {
 public:
  StageParameters(std::string stage, formats::Json values) : stage_(std::move(stage)), values_(std::move(values)) {
    if (values_.is_null()) values_ = formats::Json::object();
    if (!values_.is_object()) throw cli::InputError("parameters of stage " + stage_ + " must be a table");
  }
  StageParameters(std::string stage, formats::Json values, const std::vector<ParameterSpec>& specs)
      : StageParameters(std::move(stage), std::move(values)) {
    check_parameters(stage_, specs, values_);
  }

  // The value, or the default of the stage's declared parameter (its spec's default_text): the
  // one place a default stands (issue 24, item 7).  Reading a parameter the stage does not
  // declare, or one whose default_text describes absence rather than being a value (split
  // "all"), is a programming error (std::logic_error): such a parameter is read with optional().
  template <class T>
  T get(const std::string& key) {
    read_.insert(key);
    const auto it = values_.find(key);
    if (it != values_.end()) return convert<T>(key, *it);
    const ParameterSpec& spec = stage_parameter(stage_, key);
    const auto fallback = default_value(spec);
    if (!fallback)
      throw std::logic_error("stage " + stage_ + ", parameter '" + key + "': its default '" + spec.default_text +
                             "' is no value; read it with optional()");
    return convert<T>(key, *fallback);
  }

  // The value when given, else nullopt (for parameters whose absence means something of its own).
  template <class T>
  std::optional<T> optional(const std::string& key) {
    read_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) return std::nullopt;
    return convert<T>(key, *it);
  }

  template <class T>
  T require(const std::string& key) {
    read_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) throw cli::InputError("stage " + stage_ + " needs parameter '" + key + "'");
    return convert<T>(key, *it);
  }

  bool has(const std::string& key) const { return values_.contains(key); }

  // Call after reading: throws on any key that was not read.
  void finish() const {
    for (const auto& [key, value] : values_.items())
      if (!read_.count(key)) throw cli::InputError("stage " + stage_ + " has no parameter '" + key + "'");
  }

  const formats::Json& values() const { return values_; }

 private:
  template <class T>
  T convert(const std::string& key, const formats::Json& value) const {
    try {
      if constexpr (std::is_same_v<T, std::string>) {
        if (value.is_string()) return value.get<std::string>();
        return value.dump();
      } else if constexpr (std::is_same_v<T, bool>) {
        if (value.is_string()) return value.get<std::string>() == "true";
        return value.get<bool>();
      } else if constexpr (std::is_integral_v<T>) {
        // Checked by the stage's ParameterSpec before this; exact, never through a double.
        if (value.is_string()) {
          const std::string text = value.get<std::string>();
          T v{};
          const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
          if (ec != std::errc() || end != text.data() + text.size()) throw std::invalid_argument("not an integer: " + text);
          return v;
        }
        if (!value.is_number_integer()) throw std::invalid_argument("not an integer: " + value.dump());
        return value.get<T>();
      } else if constexpr (std::is_arithmetic_v<T>) {
        if (value.is_string()) return static_cast<T>(std::stod(value.get<std::string>()));
        return value.get<T>();
      } else {
        return value.get<T>();
      }
    } catch (const std::exception& e) {
      throw cli::InputError("stage " + stage_ + ", parameter '" + key + "': " + e.what());
    }
  }

  std::string stage_;
  formats::Json values_;
  std::set<std::string> read_;
};

}  // namespace explica::pipelines
