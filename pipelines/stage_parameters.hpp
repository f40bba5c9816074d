#pragma once
// Reads a stage's parameters from its JSON object with defaults, and refuses keys that no one
// read: a misspelt parameter in a pipeline is an error, not a silently ignored setting.
#include <limits>
#include <set>
#include <string>

#include "formats/json_view.hpp"
#include "pipelines/command_registry.hpp"

namespace explica::pipelines {

class StageParameters {
 public:
  StageParameters(std::string stage, formats::Json values) : stage_(std::move(stage)), values_(std::move(values)) {
    if (values_.is_null()) values_ = formats::Json::object();
    if (!values_.is_object()) throw cli::InputError("parameters of stage " + stage_ + " must be a table");
  }

  template <class T>
  T get(const std::string& key, T fallback) {
    read_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) return fallback;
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
        // Through a double only when range-checked first: 1e300 into an int is undefined behaviour.
        if (value.is_string() || value.is_number_float()) {
          const double d = value.is_string() ? std::stod(value.get<std::string>()) : value.get<double>();
          if (!(d >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
                d < static_cast<double>(std::numeric_limits<T>::max()) + 1.0))  // max may round up
            throw std::out_of_range("value out of range");
          return static_cast<T>(d);
        }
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
