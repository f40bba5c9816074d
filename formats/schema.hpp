#pragma once
// A record schema is declared once, as a static `fields` function that presents every member
// to a visitor in order.  The binary codec, the JSON view and the schema text (from which the
// schema hash comes) are all visitors over that one declaration, so they cannot disagree.
//
//   struct Problem {
//     static constexpr std::string_view type_name = "Problem";
//     static constexpr std::uint32_t schema_version = 1;   // top-level records only
//     std::string problem_id;
//     template <class Self, class V> static void fields(Self& self, V& v) {
//       v("problem_id", self.problem_id);
//     }
//   };
//
// Field types: bool, fixed-width integers, double, std::string, std::vector<T>, and nested
// structs that declare `type_name` and `fields` themselves.
#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace explica::formats {

template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};

// Any visitor type works for the check; this one accepts every field.
struct AnyFieldVisitor {
  template <class T>
  void operator()(std::string_view, T&) {}
};

template <class T>
concept Structured = requires(T& t, AnyFieldVisitor& v) {
  { T::type_name } -> std::convertible_to<std::string_view>;
  T::fields(t, v);
};

template <class T>
concept RecordType = Structured<T> && requires {
  { T::schema_version } -> std::convertible_to<std::uint32_t>;
};

template <class T>
concept ScalarField = std::same_as<T, bool> || std::integral<T> || std::floating_point<T>;

// The canonical schema text: IDL-like, nested types first, one line per member.  Its hash
// (XXH3-64) is the schema hash stamped into every record file; `explica records schema`
// prints the text.
std::string schema_text_for(std::string_view type_name, std::uint32_t version,
                            const std::vector<std::string>& struct_definitions);
std::uint64_t schema_hash_of(std::string_view schema_text);

namespace detail {

template <class T>
std::string idl_type_name();

struct SchemaCollector {
  std::vector<std::string>* definitions;  // nested struct definitions, dependencies first
  std::string body;

  template <class T>
  void operator()(std::string_view name, const T&) {
    body += "  " + idl_type_name<T>() + " " + std::string(name) + ";\n";
  }
};

template <class T>
void collect_struct(std::vector<std::string>& definitions) {
  SchemaCollector collector{&definitions, {}};
  static const T prototype{};
  T::fields(prototype, collector);
  std::string definition = "struct " + std::string(T::type_name) + " {\n" + collector.body + "};\n";
  for (const auto& known : definitions)
    if (known == definition) return;
  definitions.push_back(std::move(definition));
}

template <class T>
std::string idl_type_name() {
  if constexpr (std::same_as<T, bool>) return "boolean";
  else if constexpr (std::same_as<T, std::int8_t>) return "int8";
  else if constexpr (std::same_as<T, std::uint8_t>) return "uint8";
  else if constexpr (std::same_as<T, std::int16_t>) return "int16";
  else if constexpr (std::same_as<T, std::uint16_t>) return "uint16";
  else if constexpr (std::same_as<T, std::int32_t>) return "int32";
  else if constexpr (std::same_as<T, std::uint32_t>) return "uint32";
  else if constexpr (std::same_as<T, std::int64_t>) return "int64";
  else if constexpr (std::same_as<T, std::uint64_t>) return "uint64";
  else if constexpr (std::same_as<T, float>) return "float";
  else if constexpr (std::same_as<T, double>) return "double";
  else if constexpr (std::same_as<T, std::string>) return "string";
  else if constexpr (is_vector<T>::value) return "sequence<" + idl_type_name<typename T::value_type>() + ">";
  else {
    static_assert(Structured<T>, "unsupported field type in a record schema");
    return std::string(T::type_name);
  }
}

template <class T>
void collect_nested(std::vector<std::string>& definitions);

struct NestedCollector {
  std::vector<std::string>* definitions;
  template <class T>
  void operator()(std::string_view, const T&) {
    collect_nested<T>(*definitions);
  }
};

template <class T>
void collect_nested(std::vector<std::string>& definitions) {
  if constexpr (is_vector<T>::value) {
    collect_nested<typename T::value_type>(definitions);
  } else if constexpr (Structured<T>) {
    NestedCollector nested{&definitions};
    static const T prototype{};
    T::fields(prototype, nested);
    collect_struct<T>(definitions);
  }
}

}  // namespace detail

template <RecordType R>
std::string schema_text() {
  std::vector<std::string> definitions;
  detail::collect_nested<R>(definitions);
  return schema_text_for(R::type_name, R::schema_version, definitions);
}

template <RecordType R>
std::uint64_t schema_hash() {
  static const std::uint64_t hash = schema_hash_of(schema_text<R>());
  return hash;
}

}  // namespace explica::formats
