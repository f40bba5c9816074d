// The one parameter checker (parameter_spec.hpp): type, range and enumeration of every stage
// parameter and numeric flag, with one message form.
#include "pipelines/catalog/parameter_spec.hpp"

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cmath>

#include "formats/number_text.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines {
namespace {

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t k = 0; k < words.size(); ++k) out += (k ? ", " : "") + words[k];
  return out;
}

// The number rules of formats/number_text.hpp, as JSON values for the checks below.
std::optional<formats::Json> integer_from_text(const std::string& text) {
  const auto v = formats::integer_from_text(text);
  if (!v) return std::nullopt;
  return std::visit([](auto x) { return formats::Json(x); }, *v);
}

using formats::real_from_text;

bool integer_allowed(const formats::Json& v, std::int64_t min, std::uint64_t max) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    return (min <= 0 || u >= static_cast<std::uint64_t>(min)) && u <= max;
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    return i >= min && (i < 0 || static_cast<std::uint64_t>(i) <= max);
  }
  return false;
}

std::string real_text(double v) {
  if (v == std::numeric_limits<double>::max()) return "inf)";
  return fmt::format("{}", v);
}

bool printable(const std::string& s) {
  for (const unsigned char c : s)
    if (c < 0x20 || c == 0x7f) return false;
  return !s.empty();
}

}  // namespace

std::string ParameterSpec::allowed() const {
  switch (type) {
    case Type::Integer:
      return fmt::format("an integer in [{}, {}]", min_integer, max_integer);
    case Type::Real: {
      const std::string upper = max_real == std::numeric_limits<double>::max() ? "inf)"
                                : real_text(max_real) + (max_excluded ? ")" : "]");
      return fmt::format("a finite number in {}{}, {}", min_excluded ? "(" : "[", real_text(min_real), upper);
    }
    case Type::Boolean:
      return "true or false";
    case Type::Choice:
      return "one of " + joined(choices);
    case Type::ChoiceList:
      if (choices.empty()) return "a comma-separated list of " + joined(items);
      return "one of " + joined(choices) + ", or a comma-separated list of " + joined(items);
    case Type::Text:
      return "a text of at most 4096 printable characters";
  }
  return {};
}

std::optional<std::string> ParameterSpec::problem(const formats::Json& value) const {
  const std::string must = "must be " + allowed();
  switch (type) {
    case Type::Integer: {
      formats::Json v = value;
      if (value.is_string()) {
        const auto parsed = integer_from_text(value.get<std::string>());
        if (!parsed) return must;
        v = *parsed;
      }
      if (!integer_allowed(v, min_integer, max_integer)) return must;
      return std::nullopt;
    }
    case Type::Real: {
      double v = 0;
      if (value.is_string()) {
        const auto parsed = real_from_text(value.get<std::string>());
        if (!parsed) return must;
        v = *parsed;
      } else if (value.is_number()) {
        v = value.get<double>();
      } else {
        return must;
      }
      if (!std::isfinite(v) || v < min_real || v > max_real || (min_excluded && v == min_real) ||
          (max_excluded && v == max_real))
        return must;
      return std::nullopt;
    }
    case Type::Boolean:
      if (value.is_boolean()) return std::nullopt;
      if (value.is_string() && (value.get<std::string>() == "true" || value.get<std::string>() == "false"))
        return std::nullopt;
      return must;
    case Type::Choice:
      if (value.is_string())
        for (const auto& c : choices)
          if (value.get<std::string>() == c) return std::nullopt;
      return must;
    case Type::ChoiceList: {
      if (!value.is_string()) return must;
      const std::string text = value.get<std::string>();
      for (const auto& c : choices)
        if (text == c) return std::nullopt;
      if (text.empty()) return must;
      std::size_t start = 0;
      while (start <= text.size()) {
        auto comma = text.find(',', start);
        if (comma == std::string::npos) comma = text.size();
        const std::string item = text.substr(start, comma - start);
        bool known = false;
        for (const auto& i : items) known = known || item == i;
        if (!known) return must;
        start = comma + 1;
      }
      return std::nullopt;
    }
    case Type::Text:
      if (value.is_string() && value.get<std::string>().size() <= 4096 &&
          (value.get<std::string>().empty() || printable(value.get<std::string>())))
        return std::nullopt;
      return must;
  }
  return must;
}

namespace {
// What every kind of spec starts from.
ParameterSpec named_spec(std::string name, ParameterSpec::Type type, std::string default_text, std::string help) {
  ParameterSpec s;
  s.name = std::move(name);
  s.type = type;
  s.default_text = std::move(default_text);
  s.help = std::move(help);
  return s;
}
}  // namespace

ParameterSpec integer_parameter(std::string name, std::int64_t min, std::uint64_t max, std::string default_text,
                                std::string help) {
  ParameterSpec s = named_spec(std::move(name), ParameterSpec::Type::Integer, std::move(default_text), std::move(help));
  s.min_integer = min;
  s.max_integer = max;
  return s;
}

ParameterSpec real_parameter(std::string name, double min, double max, std::string default_text, std::string help) {
  ParameterSpec s = named_spec(std::move(name), ParameterSpec::Type::Real, std::move(default_text), std::move(help));
  s.min_real = min;
  s.max_real = max;
  return s;
}

ParameterSpec boolean_parameter(std::string name, std::string default_text, std::string help) {
  return named_spec(std::move(name), ParameterSpec::Type::Boolean, std::move(default_text), std::move(help));
}

ParameterSpec choice_parameter(std::string name, std::vector<std::string> choices, std::string default_text,
                               std::string help) {
  ParameterSpec s = named_spec(std::move(name), ParameterSpec::Type::Choice, std::move(default_text), std::move(help));
  s.choices = std::move(choices);
  return s;
}

ParameterSpec choice_list_parameter(std::string name, std::vector<std::string> choices, std::vector<std::string> items,
                                    std::string default_text, std::string help) {
  ParameterSpec s = choice_parameter(std::move(name), std::move(choices), std::move(default_text), std::move(help));
  s.type = ParameterSpec::Type::ChoiceList;
  s.items = std::move(items);
  return s;
}

ParameterSpec text_parameter(std::string name, std::string default_text, std::string help) {
  return named_spec(std::move(name), ParameterSpec::Type::Text, std::move(default_text), std::move(help));
}

ParameterSpec file_glob_parameter(std::string name, std::string default_text, std::string help) {
  ParameterSpec s = text_parameter(std::move(name), std::move(default_text), std::move(help));
  s.file_glob = true;
  return s;
}

ParameterSpec file_parameter(std::string name, std::string default_text, std::string help) {
  ParameterSpec s = text_parameter(std::move(name), std::move(default_text), std::move(help));
  s.names_file = true;
  return s;
}

ParameterSpec seed_parameter(std::string default_text, std::string help) {
  return integer_parameter("seed", 0, std::numeric_limits<std::uint64_t>::max(), std::move(default_text),
                           std::move(help));
}

ParameterSpec threads_parameter(std::string default_text, std::string help, bool zero_is_auto) {
  ParameterSpec s =
      integer_parameter("threads", zero_is_auto ? 0 : 1, kMaxThreads, std::move(default_text), std::move(help));
  s.identity = false;  // how many workers, never what they make (issue 15, item 9)
  return s;
}

formats::Json identity_value(const ParameterSpec& spec, const formats::Json& value) {
  switch (spec.type) {
    case ParameterSpec::Type::Integer:
      if (value.is_string())
        if (const auto parsed = integer_from_text(value.get<std::string>())) return *parsed;
      return value;
    case ParameterSpec::Type::Real:
      if (value.is_number()) return formats::Json(value.get<double>());
      if (value.is_string())
        if (const auto parsed = real_from_text(value.get<std::string>())) return formats::Json(*parsed);
      return value;
    case ParameterSpec::Type::Boolean:
      if (value.is_string()) return formats::Json(value.get<std::string>() == "true");
      return value;
    default:
      return value;
  }
}

std::string shown_value(const formats::Json& value) {
  std::string text;
  if (value.is_number_float() && !std::isfinite(value.get<double>()))
    return std::isnan(value.get<double>()) ? "nan" : value.get<double>() > 0 ? "inf" : "-inf";
  if (value.is_string() && printable(value.get<std::string>()) && value.get<std::string>().size() <= 80)
    text = value.get<std::string>();
  else
    text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

const ParameterSpec* find_parameter(const std::vector<ParameterSpec>& specs, const std::string& name) {
  for (const auto& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}

void check_parameters(const std::string& stage, const std::vector<ParameterSpec>& specs, const formats::Json& values) {
  if (values.is_null()) return;
  if (!values.is_object()) throw cli::InputError("parameters of stage " + stage + " must be a table");
  for (const auto& [key, value] : values.items()) {
    const ParameterSpec* spec = find_parameter(specs, key);
    const std::string head = "stage " + stage + ", parameter '" + shown_value(key) + "' = " + shown_value(value) + ": ";
    if (!spec) {
      std::vector<std::string> names;
      for (const auto& s : specs) names.push_back(s.name);
      throw cli::InputError(head + "not a parameter of " + stage + " (its parameters: " + joined(names) + ")");
    }
    if (const auto why = spec->problem(value)) throw cli::InputError(head + *why);
  }
}

formats::Json parameter_value_from_text(const std::string& text) {
  const auto parsed = formats::Json::parse(text, nullptr, false);
  if (parsed.is_discarded() || parsed.is_object() || parsed.is_array()) return formats::Json(text);
  // nlohmann reads 1e400 as inf: keep the text, so that the check names what was written.
  if (parsed.is_number_float() && !std::isfinite(parsed.get<double>())) return formats::Json(text);
  return parsed;
}

std::optional<formats::Json> default_value(const ParameterSpec& spec) {
  formats::Json value = parameter_value_from_text(spec.default_text);
  // Text parameters take the text as it stands ("0.1" of label's noise is a text, not a number).
  if (spec.type == ParameterSpec::Type::Text || spec.type == ParameterSpec::Type::Choice ||
      spec.type == ParameterSpec::Type::ChoiceList)
    value = formats::Json(spec.default_text);
  if (spec.problem(value)) return std::nullopt;
  return value;
}

CLI::Validator flag_check(const ParameterSpec& spec, const std::string& flag) {
  std::string description;
  switch (spec.type) {
    case ParameterSpec::Type::Integer:
      description = fmt::format("INT in [{}, {}]", spec.min_integer, spec.max_integer);
      break;
    case ParameterSpec::Type::Real:
      description = "NUMBER, " + spec.allowed().substr(2);
      break;
    default:
      description = spec.allowed();
  }
  CLI::Validator validator(
      [spec, flag](std::string& text) -> std::string {
        if (const auto why = spec.problem(parameter_value_from_text(text)))
          throw cli::InputError("option " + flag + " = " + shown_value(formats::Json(text)) + ": " + *why);
        return {};
      },
      description);
  validator.name(kFlagCheckName);
  return validator;
}

}  // namespace explica::pipelines
