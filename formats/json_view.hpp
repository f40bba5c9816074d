#pragma once
// Records as JSON (`explica records cat`, label import/export, reports).  Field order follows
// the schema, so the JSON of the same record is the same text.
#include <cmath>
#include <limits>
#include <type_traits>
#include <nlohmann/json.hpp>
#include <string>

#include "formats/binary_codec.hpp"
#include "formats/json_fields.hpp"
#include "formats/schema.hpp"

namespace explica::formats {

using Json = nlohmann::ordered_json;

class JsonEncoder {
 public:
  explicit JsonEncoder(Json& out) : out_(out) {}

  template <class T>
  void operator()(std::string_view name, const T& value) {
    out_[std::string(name)] = to_json(value);
  }

  template <class T>
  static Json to_json(const T& value) {
    if constexpr (std::floating_point<T>) {
      if (!std::isfinite(value)) return Json(nullptr);  // JSON has no NaN; null means "not defined"
      return Json(value);
    } else if constexpr (ScalarField<T> || std::same_as<T, std::string>) {
      return Json(value);
    } else if constexpr (is_vector<T>::value) {
      Json array = Json::array();
      for (const auto& element : value) array.push_back(to_json(element));
      return array;
    } else {
      Json object = Json::object();
      JsonEncoder nested(object);
      T::fields(value, nested);
      return object;
    }
  }

 private:
  Json& out_;
};

class JsonDecoder {
 public:
  explicit JsonDecoder(const Json& in) : in_(in) {}

  template <class T>
  void operator()(std::string_view name, T& value) {
    const auto it = in_.find(std::string(name));
    if (it == in_.end()) return;  // absent fields keep their defaults
    from_json(*it, value, name);
  }

  template <class T>
  static void from_json(const Json& j, T& value, std::string_view name = "") {
    try {
      // Exact types (formats/json_fields.hpp): an integer field takes only a JSON integer in its
      // range (2.5 or 2.0 into a cost, -1 into a count are refused, never truncated or wrapped), a
      // boolean only true/false, a string only a string; a real any number, null meaning NaN.
      // The field's name joins the message only on a refusal (below): no string built per value.
      static const std::string field;
      if constexpr (std::floating_point<T>) {
        value = j.is_null() ? std::numeric_limits<T>::quiet_NaN() : static_cast<T>(json_number(j, field));
      } else if constexpr (std::same_as<T, bool>) {
        value = json_boolean(j, field);
      } else if constexpr (std::integral<T> && std::is_unsigned_v<T>) {
        value = static_cast<T>(json_unsigned(j, field, std::numeric_limits<T>::max()));
      } else if constexpr (std::integral<T>) {
        value = static_cast<T>(json_integer(j, field, std::numeric_limits<T>::min(), std::numeric_limits<T>::max()));
      } else if constexpr (std::same_as<T, std::string>) {
        value = json_string(j, field);
      } else if constexpr (is_vector<T>::value) {
        if (!j.is_array()) throw DecodeError("expected an array");
        value.resize(j.size());
        for (std::size_t i = 0; i < j.size(); ++i) from_json(j[i], value[i], name);
      } else {
        if (!j.is_object()) throw DecodeError("expected an object");
        JsonDecoder nested(j);
        T::fields(value, nested);
      }
    } catch (const JsonFieldError& e) {  // " must be ..., found ..."
      throw DecodeError("field '" + std::string(name) + "'" + e.what());
    } catch (const nlohmann::json::exception& e) {
      throw DecodeError("field '" + std::string(name) + "': " + e.what());
    }
  }

 private:
  const Json& in_;
};

template <Structured R>
Json to_json(const R& record) {
  return JsonEncoder::to_json(record);
}

template <Structured R>
R from_json(const Json& j) {
  R record{};
  JsonDecoder::from_json(j, record);
  return record;
}

}  // namespace explica::formats
