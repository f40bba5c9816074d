// The Slurm resource keys of run --slurm and [steps.slurm] (see slurm_resources.hpp).
#include "pipelines/runner/slurm_resources.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "pipelines/catalog/parameter_spec.hpp"

namespace explica::pipelines {

namespace {

using Form = SlurmResourceKey::Form;

// Bounds: cpus as --slurm-cpus always took them; factors above 100 are a typo, not a plan.
const ParameterSpec kCpus = integer_parameter("cpus", 1, 4096, "cluster default", "CPUs per job");
const ParameterSpec kFactor = real_parameter("factor", 1, 100, "1", "retry factor");

// The executor passes these itself; an extra argument must not change them.
const char* const kReservedArguments[] = {"--array", "-a", "--output", "-o", "--error", "-e", "--wrap",
                                          "--parsable", "--chdir", "-D", "--job-name", "-J"};

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::optional<std::uint64_t> small_number(const std::string& s) {
  if (!all_digits(s) || s.size() > 9) return std::nullopt;
  return std::stoull(s);
}

std::optional<std::string> text_problem(const nlohmann::json& v) {
  if (!v.is_string() || v.get<std::string>().empty()) return std::string("must be a non-empty string");
  return std::nullopt;
}

// A string or a non-empty list of strings, each passing `each`.
std::optional<std::string> list_problem(const nlohmann::json& v, const std::string& what,
                                        std::optional<std::string> (*each)(const std::string&)) {
  const bool list = v.is_array();
  if (!v.is_string() && !(list && !v.empty())) return "must be " + what + " or a non-empty list of them";
  for (const auto& item : list ? v : nlohmann::json::array({v})) {
    if (!item.is_string()) return "must be " + what + " or a non-empty list of them, found " + shown_value(formats::Json(item));
    if (auto why = each(item.get<std::string>())) return shown_value(formats::Json(item)) + ": " + *why;
  }
  return std::nullopt;
}

std::optional<std::string> memory_problem(const std::string& s) {
  if (!slurm_memory_mb(s)) return std::string("not a Slurm memory size (an integer with K, M, G or T; M when none)");
  return std::nullopt;
}

std::optional<std::string> time_problem(const std::string& s) {
  if (!slurm_time_seconds(s))
    return std::string("not a Slurm time (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, UNLIMITED)");
  return std::nullopt;
}

std::optional<std::string> argument_problem(const std::string& s) {
  if (s.size() < 2 || s[0] != '-') return std::string("an sbatch option, starting with '-' (one argument each)");
  const std::string name = s.substr(0, s.find('='));
  for (const char* reserved : kReservedArguments)
    if (name == reserved) return "explica sets " + name + " itself";
  return std::nullopt;
}

nlohmann::json as_list(const nlohmann::json& v) { return v.is_array() ? v : nlohmann::json::array({v}); }

// A checked value in the one form the getters read: lists always lists, numbers as numbers.
nlohmann::json normalized(const SlurmResourceKey& key, const nlohmann::json& v) {
  switch (key.form) {
    case Form::PerAttempt:
    case Form::Arguments: return as_list(v);
    case Form::Count: return nlohmann::json(identity_value(kCpus, formats::Json(v)));
    case Form::Factor: return nlohmann::json(identity_value(kFactor, formats::Json(v)));
    default: return v;
  }
}

// The a-th value of a per-attempt list (the last repeating), in `unit`s, times factor^(a - n).
template <typename Parse>
std::optional<std::string> per_attempt(const nlohmann::json& values, const std::string& key, const std::string& factor_key,
                                       unsigned attempt, std::optional<std::uint64_t> default_units, Parse parse,
                                       std::string (*print)(std::uint64_t)) {
  const double factor = values.contains(factor_key) ? values.at(factor_key).get<double>() : 1.0;
  std::uint64_t base = 0;
  unsigned given = 0;  // attempts the list covers as written
  if (values.contains(key)) {
    const auto list = values.at(key);
    given = static_cast<unsigned>(list.size());
    const std::string text = list.at(std::min<std::size_t>(std::max(attempt, 1u), list.size()) - 1).get<std::string>();
    const auto units = parse(text);
    if (attempt <= given || !units || *units == kSlurmUnlimitedTime || factor == 1.0) return text;
    base = *units;
  } else if (default_units) {
    base = *default_units;
  } else {
    return std::nullopt;
  }
  const unsigned raised = attempt > std::max(given, 1u) ? attempt - std::max(given, 1u) : 0;
  return print(static_cast<std::uint64_t>(std::ceil(double(base) * std::pow(factor, raised))));
}

std::string megabytes_text(std::uint64_t mb) { return fmt::format("{}M", mb); }

std::string retry_factor_help(const std::string& flag, const std::string& what) {
  return "with --slurm: each retry past the " + flag + " list asks for F times the " + what +
         " of the attempt before (1..100, default 1)";
}

}  // namespace

std::string SlurmResourceKey::flag() const {
  std::string f = "--slurm-" + key;
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

const std::vector<SlurmResourceKey>& slurm_resource_keys() {
  static const std::vector<SlurmResourceKey> keys = {
      {"partition", Form::Text, "--partition", "with --slurm: sbatch --partition"},
      {"account", Form::Text, "--account", "with --slurm: sbatch --account"},
      {"qos", Form::Text, "--qos", "with --slurm: sbatch --qos (quality of service)"},
      {"constraint", Form::Text, "--constraint", "with --slurm: sbatch --constraint (node features, e.g. avx512)"},
      {"gres", Form::Text, "--gres", "with --slurm: sbatch --gres per job (e.g. gpu:1, gpu:a100:2)"},
      {"gpus", Form::Text, "--gpus", "with --slurm: sbatch --gpus per job (e.g. 1, a100:2)"},
      {"time", Form::PerAttempt, "",
       "with --slurm: sbatch --time per job (e.g. 30, 2:00:00, 1-0); a comma list gives one per attempt "
       "(30,2:00:00: a retry asks for 2 hours)"},
      {"mem", Form::PerAttempt, "",
       "with --slurm: sbatch --mem per job (e.g. 500M, 4G; a comma list gives one per attempt, 2G,8G); default: "
       "computed per step from its last run's measured peak, else from its input's size"},
      {"cpus", Form::Count, "", "with --slurm: sbatch --cpus-per-task (also each stage's threads)"},
      {"mem_retry_factor", Form::Factor, "", retry_factor_help("--slurm-mem", "memory")},
      {"time_retry_factor", Form::Factor, "", retry_factor_help("--slurm-time", "time")},
      {"extra", Form::Arguments, "",
       "with --slurm: one more sbatch argument, passed as written (repeatable; e.g. --slurm-extra=--exclusive)"},
  };
  return keys;
}

const SlurmResourceKey* find_slurm_resource_key(const std::string& key) {
  for (const auto& k : slurm_resource_keys())
    if (k.key == key) return &k;
  return nullptr;
}

const ParameterSpec* slurm_resource_number_spec(const SlurmResourceKey& key) {
  return key.form == Form::Count ? &kCpus : key.form == Form::Factor ? &kFactor : nullptr;
}

std::optional<std::string> slurm_resource_problem(const SlurmResourceKey& key, const nlohmann::json& value) {
  switch (key.form) {
    case Form::Text:
      return text_problem(value);
    case Form::PerAttempt:
      return key.key == "mem" ? list_problem(value, "a memory size such as \"4G\"", memory_problem)
                              : list_problem(value, "a time such as \"2:00:00\"", time_problem);
    case Form::Count:
      return kCpus.problem(formats::Json(value));
    case Form::Factor:
      return kFactor.problem(formats::Json(value));
    case Form::Arguments:
      return list_problem(value, "an sbatch argument", argument_problem);
  }
  return std::nullopt;
}

nlohmann::json slurm_resource_value_from_text(const SlurmResourceKey& key, const std::string& text) {
  switch (key.form) {
    case Form::PerAttempt: {
      nlohmann::json list = nlohmann::json::array();
      std::size_t start = 0;
      for (;;) {
        const auto comma = text.find(',', start);
        list.push_back(text.substr(start, comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      return list;
    }
    case Form::Count:
    case Form::Factor:
      return nlohmann::json(parameter_value_from_text(text));
    default:
      return text;
  }
}

SlurmResources SlurmResources::overridden_by(const nlohmann::json& table) const {
  SlurmResources r = *this;
  if (!table.is_object()) return r;
  for (const auto& [key, value] : table.items()) {
    const SlurmResourceKey* k = find_slurm_resource_key(key);
    if (!k) continue;  // the loader refused unknown keys
    r.values[key] = normalized(*k, value);
  }
  return r;
}

std::string SlurmResources::text(const std::string& key) const {
  return values.contains(key) && values.at(key).is_string() ? values.at(key).get<std::string>() : std::string();
}

unsigned SlurmResources::count(const std::string& key) const {
  return values.contains(key) && values.at(key).is_number_integer() ? values.at(key).get<unsigned>() : 0;
}

std::vector<std::string> SlurmResources::arguments() const {
  std::vector<std::string> out;
  if (values.contains("extra"))
    for (const auto& a : as_list(values.at("extra"))) out.push_back(a.get<std::string>());
  return out;
}

std::optional<std::string> SlurmResources::mem_for_attempt(unsigned attempt, std::optional<std::uint64_t> default_mb) const {
  return per_attempt(values, "mem", "mem_retry_factor", attempt, default_mb, slurm_memory_mb, megabytes_text);
}

std::optional<std::string> SlurmResources::time_for_attempt(unsigned attempt) const {
  return per_attempt(values, "time", "time_retry_factor", attempt, std::nullopt, slurm_time_seconds, slurm_time_text);
}

std::optional<std::uint64_t> slurm_memory_mb(const std::string& text) {
  std::string digits = text;
  std::uint64_t per_unit_kb = 1024;  // M
  if (!digits.empty() && std::isalpha(static_cast<unsigned char>(digits.back()))) {
    switch (std::toupper(static_cast<unsigned char>(digits.back()))) {
      case 'K': per_unit_kb = 1; break;
      case 'M': per_unit_kb = 1024; break;
      case 'G': per_unit_kb = 1024 * 1024; break;
      case 'T': per_unit_kb = 1024ull * 1024 * 1024; break;
      default: return std::nullopt;
    }
    digits.pop_back();
  }
  const auto n = small_number(digits);
  if (!n) return std::nullopt;
  return (*n * per_unit_kb + 1023) / 1024;
}

std::optional<std::uint64_t> slurm_time_seconds(const std::string& text) {
  std::string upper = text;
  for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper == "UNLIMITED" || upper == "INFINITE") return kSlurmUnlimitedTime;
  std::uint64_t days = 0;
  std::string rest = text;
  const auto dash = text.find('-');
  if (dash != std::string::npos) {
    const auto d = small_number(text.substr(0, dash));
    if (!d) return std::nullopt;
    days = *d;
    rest = text.substr(dash + 1);
  }
  std::vector<std::uint64_t> parts;
  std::size_t start = 0;
  for (;;) {
    const auto colon = rest.find(':', start);
    const auto n = small_number(rest.substr(start, colon - start));
    if (!n) return std::nullopt;
    parts.push_back(*n);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() > 3) return std::nullopt;
  std::uint64_t seconds = 0;
  if (dash != std::string::npos) {  // D-H, D-H:M, D-H:M:S
    seconds = parts[0] * 3600 + (parts.size() > 1 ? parts[1] * 60 : 0) + (parts.size() > 2 ? parts[2] : 0);
  } else if (parts.size() == 1) {  // minutes
    seconds = parts[0] * 60;
  } else if (parts.size() == 2) {  // minutes:seconds
    seconds = parts[0] * 60 + parts[1];
  } else {  // hours:minutes:seconds
    seconds = parts[0] * 3600 + parts[1] * 60 + parts[2];
  }
  return days * 86400 + seconds;
}

std::string slurm_time_text(std::uint64_t seconds) {
  const std::uint64_t days = seconds / 86400, rest = seconds % 86400;
  const std::string hms = fmt::format("{:02}:{:02}:{:02}", rest / 3600, rest / 60 % 60, rest % 60);
  return days > 0 ? fmt::format("{}-{}", days, hms) : hms;
}

}  // namespace explica::pipelines
