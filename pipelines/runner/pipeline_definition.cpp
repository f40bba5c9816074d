#include "pipelines/runner/pipeline_definition.hpp"

#include <toml++/toml.h>

#include <cctype>
#include <functional>
#include <set>

#include "pipelines/errors/errors.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/runner/slurm_resources.hpp"

#ifndef EXPLICA_SOURCE_TREE
#define EXPLICA_SOURCE_TREE "."
#endif

namespace explica::pipelines {
namespace {

nlohmann::json to_json(const toml::node& node) {
  if (const auto* t = node.as_table()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [key, value] : *t) j[std::string(key.str())] = to_json(value);
    return j;
  }
  if (const auto* a = node.as_array()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& value : *a) j.push_back(to_json(value));
    return j;
  }
  if (const auto* s = node.as_string()) return s->get();
  if (const auto* i = node.as_integer()) return i->get();
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* b = node.as_boolean()) return b->get();
  const auto& s = node.source().begin;
  throw cli::InputError((node.source().path ? *node.source().path : std::string("pipeline")) + ":" +
                        std::to_string(s.line) + ":" + std::to_string(s.column) +
                        ": unsupported TOML value (dates are not parameters)");
}

std::string where(const std::filesystem::path& file, const toml::source_region& region) {
  const auto& s = region.begin;
  return file.string() + ":" + std::to_string(s.line) + ":" + std::to_string(s.column);
}
std::string where(const std::filesystem::path& file, const toml::node& node) { return where(file, node.source()); }

// A table's keys must be among `allowed`: a misspelt key is an error naming file:line:col and key.
void check_keys(const std::filesystem::path& file, const toml::table& table, const std::string& what,
                const std::set<std::string>& allowed) {
  for (const auto& [key, value] : table) {
    if (allowed.count(std::string(key.str()))) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw cli::InputError(where(file, key.source()) + ": unknown key '" + std::string(key.str()) + "' in " + what +
                          " (allowed: " + list + ")");
  }
}

// A string field of a step or report ("" when absent); anything but a string is an error.
std::string text_field(const nlohmann::json& j, const std::string& key, const std::string& location,
                       const std::string& fallback = "") {
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  if (!it->is_string()) throw cli::InputError(location + ": '" + key + "' must be a string, got " + shown_value(*it));
  return it->get<std::string>();
}

// `foreach = { level = [1, 2], templates = ["paper", "ours"] }` makes one step per combination,
// with "{level}" and "{templates}" replaced in every string of the step; a string that is just
// "{level}" takes the value itself (so numbers stay numbers).
std::vector<nlohmann::json> expand_foreach(const nlohmann::json& step, const std::string& location) {
  if (!step.contains("foreach")) return {step};
  const nlohmann::json& loops = step["foreach"];
  if (!loops.is_object() || loops.empty()) throw cli::InputError(location + ": foreach must be a table of arrays");
  // Bounded before anything is made: the product of the value counts.
  std::size_t total = 1;
  for (const auto& [name, values] : loops.items()) {
    if (!values.is_array() || values.empty()) throw cli::InputError(location + ": foreach." + name + " must be a non-empty array");
    for (const auto& value : values)
      if (!value.is_string() && !value.is_number_integer() && !value.is_boolean())
        throw cli::InputError(location + ": foreach." + name + " = " + shown_value(value) +
                              ": values must be strings, integers or booleans");
    if (values.size() > kMaxPipelineSteps || total * values.size() > kMaxPipelineSteps)
      throw cli::InputError(location + ": foreach makes more than " + std::to_string(kMaxPipelineSteps) +
                            " steps (the limit of a pipeline)");
    total *= values.size();
  }
  std::vector<nlohmann::json> combos{nlohmann::json::object()};
  for (const auto& [name, values] : loops.items()) {
    std::vector<nlohmann::json> next;
    for (const auto& combo : combos)
      for (const auto& value : values) {
        nlohmann::json c = combo;
        c[name] = value;
        next.push_back(c);
      }
    combos = std::move(next);
  }
  std::vector<nlohmann::json> out;
  for (const auto& combo : combos) {
    std::function<nlohmann::json(const nlohmann::json&)> substitute = [&](const nlohmann::json& j) -> nlohmann::json {
      if (j.is_string()) {
        std::string text = j.get<std::string>();
        for (const auto& [name, value] : combo.items()) {
          const std::string placeholder = "{" + name + "}";
          if (text == placeholder) return value;
          const std::string replacement = value.is_string() ? value.get<std::string>() : value.dump();
          for (auto pos = text.find(placeholder); pos != std::string::npos; pos = text.find(placeholder, pos + replacement.size()))
            text.replace(pos, placeholder.size(), replacement);
        }
        return text;
      }
      if (j.is_object()) {
        nlohmann::json o = nlohmann::json::object();
        for (const auto& [k, v] : j.items()) o[substitute(k).get<std::string>()] = substitute(v);
        return o;
      }
      if (j.is_array()) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& v : j) a.push_back(substitute(v));
        return a;
      }
      return j;
    };
    nlohmann::json expanded = step;
    expanded.erase("foreach");
    out.push_back(substitute(expanded));
  }
  return out;
}

// [steps.slurm]: the resources of this step's Slurm jobs (pipelines/slurm/), checked against the
// one table of keys (runner/slurm_resources.hpp).  A value holding a foreach placeholder ("{mem}")
// is checked once substituted (step_from_json: the step's line).
void check_slurm_table(const std::filesystem::path& file, const toml::node& node) {
  const toml::table* t = node.as_table();
  if (!t) throw cli::InputError(where(file, node) + ": slurm must be a table ([steps.slurm])");
  std::set<std::string> keys;
  for (const auto& k : slurm_resource_keys()) keys.insert(k.key);
  check_keys(file, *t, "[steps.slurm]", keys);
  for (const auto& [key, value] : *t) {
    const nlohmann::json j = to_json(value);
    if (j.dump().find('{') != std::string::npos) continue;
    if (const auto why = slurm_resource_problem(*find_slurm_resource_key(std::string(key.str())), j))
      throw cli::InputError(where(file, value) + ": slurm." + std::string(key.str()) + " " + *why);
  }
}

StepDefinition step_from_json(const PipelineDefinition& p, const nlohmann::json& j, const std::string& location) {
  StepDefinition step;
  step.id = text_field(j, "id", location);
  step.stage = text_field(j, "stage", location);
  if (step.id.empty() || step.stage.empty()) throw cli::InputError(location + ": a step needs id and stage");
  check_file_name(location + ": step id", step.id);
  if (p.find(step.id)) throw cli::InputError(location + ": step id '" + step.id + "' used twice");
  const StageKind* kind = find_stage_kind(step.stage);
  if (!kind) throw cli::InputError(location + ": unknown stage '" + step.stage + "' (explica stages lists them)");
  step.output = text_field(j, "output", location, step.id + ".rec");
  check_file_name(location + ": step " + step.id + ": output", step.output);
  // The runner's own files in the folder: a step must not overwrite them, nor be named like a
  // temporary the runner removes at start.
  if (step.output == "manifest.json" || step.output == "report" || step.output == "report.md" ||
      step.output == p.report_page || is_interrupted_write_name(step.output))
    throw cli::InputError(location + ": step " + step.id + ": output '" + step.output +
                          "' is a name the runner keeps for itself (manifest.json, report, report pages, *.tmp-PID)");
  for (const auto& other : p.steps)
    if (other.output == step.output)
      throw cli::InputError(location + ": step " + step.id + ": output '" + step.output + "' is also step " +
                            other.id + "'s output");
  step.parameters = j.value("parameters", nlohmann::json::object());
  if (!step.parameters.is_object()) throw cli::InputError(location + ": step " + step.id + ": parameters must be a table");
  try {
    check_stage_parameters(*kind, step.parameters);
  } catch (const cli::InputError& e) {
    throw cli::InputError(location + ": step " + step.id + ": " + e.what());
  }
  step.slurm = j.value("slurm", nlohmann::json());
  if (step.slurm.is_object())
    for (const auto& [key, value] : step.slurm.items())
      if (const SlurmResourceKey* k = find_slurm_resource_key(key))
        if (const auto why = slurm_resource_problem(*k, value))
          throw cli::InputError(location + ": step " + step.id + ": slurm." + key + " " + *why);
  const nlohmann::json inputs = j.value("inputs", nlohmann::json::object());
  if (!inputs.is_object()) throw cli::InputError(location + ": step " + step.id + ": inputs must be a table");
  for (const auto& [role, value] : inputs.items()) {
    if (!value.is_string()) throw cli::InputError(location + ": input '" + role + "' must be a string");
    const std::string text = value.get<std::string>();
    if (text.rfind("file:", 0) != 0 && !p.find(text))
      throw cli::InputError(location + ": step " + step.id + ": input '" + role + "' names step '" + text +
                            "', which is not an earlier step");
    step.inputs.emplace(role, text);
  }
  for (const auto& role : kind->inputs)
    if (!role.optional && !step.inputs.count(role.role))
      throw cli::InputError(location + ": step " + step.id + ": stage " + kind->name + " needs input '" + role.role + "'");
  for (const auto& [role, source] : step.inputs) {
    bool known = false;
    for (const auto& r : kind->inputs) known = known || r.role == role;
    if (!known) throw cli::InputError(location + ": step " + step.id + ": stage " + kind->name + " has no input '" + role + "'");
  }
  return step;
}

}  // namespace

const StepDefinition* PipelineDefinition::find(const std::string& id) const {
  for (const auto& step : steps)
    if (step.id == id) return &step;
  return nullptr;
}

std::filesystem::path resolve_pipeline_path(const std::string& name) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  for (const fs::path& base : {fs::path("."), fs::path("pipelines"), fs::path(EXPLICA_SOURCE_TREE) / "pipelines"}) {
    candidates.push_back(base / name);
    candidates.push_back(base / (name + ".toml"));
  }
  for (const auto& c : candidates)
    if (fs::is_regular_file(c)) return c;
  throw cli::InputError("no pipeline '" + name + "' (looked for " + name + "[.toml] here, in pipelines/ and in " +
                        EXPLICA_SOURCE_TREE "/pipelines)");
}

namespace {

PipelineDefinition load_pipeline_at_depth(const std::filesystem::path& path, int depth) {
  if (depth > kMaxIncludeDepth)
    throw cli::InputError(path.string() + ": includes nest deeper than " + std::to_string(kMaxIncludeDepth) +
                          " (an include cycle?)");
  if (!std::filesystem::is_regular_file(path)) throw cli::InputError(path.string() + ": no such pipeline file");
  std::error_code size_error;
  const auto size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxPipelineFileBytes)
    throw cli::InputError(path.string() + ": " + std::to_string(size) + " bytes; a pipeline file has at most " +
                          std::to_string(kMaxPipelineFileBytes));
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw cli::InputError(path.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                          std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  check_keys(path, table, "the pipeline", {"name", "description", "output_dir", "include", "steps", "reports"});
  for (const char* key : {"name", "description", "output_dir", "include"})
    if (const toml::node* node = table.get(key); node && !node->is_string())
      throw cli::InputError(where(path, *node) + ": '" + key + "' must be a string");
  PipelineDefinition p;
  // include = "other.toml": start from that pipeline's steps and dataset folder, so a pipeline can
  // report on another's data (cost reports on fig6's plans) without repeating or rerunning it.
  if (const auto include = table["include"].value<std::string>()) {
    p = load_pipeline_at_depth(path.parent_path() / *include, depth + 1);
    p.reports.clear();
    p.report_page.clear();
  }
  p.source = path;
  p.name = table["name"].value_or(path.stem().string());
  if (table.get("name")) check_file_name(path.string() + ": pipeline name", p.name);
  p.description = table["description"].value_or(p.description);
  p.output_dir = table["output_dir"].value_or(p.output_dir.empty() ? "out/" + p.name : p.output_dir.string());
  if (p.report_page.empty()) p.report_page = p.name + "-report.md";
  if (table.get("steps") && !table["steps"].as_array())
    throw cli::InputError(where(path, *table.get("steps")) + ": steps must be [[steps]] tables");
  if (table.get("reports") && !table["reports"].as_array())
    throw cli::InputError(where(path, *table.get("reports")) + ": reports must be [[reports]] tables");
  const auto* steps = table["steps"].as_array();
  if ((!steps || steps->empty()) && p.steps.empty()) throw cli::InputError(path.string() + ": a pipeline needs [[steps]]");
  if (steps) for (const auto& node : *steps) {
    if (!node.as_table()) throw cli::InputError(where(path, node) + ": each [[steps]] entry is a table");
    check_keys(path, *node.as_table(), "[[steps]]", {"id", "stage", "inputs", "output", "parameters", "foreach", "slurm"});
    if (const toml::node* slurm = node.as_table()->get("slurm")) check_slurm_table(path, *slurm);
    for (const auto& expanded : expand_foreach(to_json(node), where(path, node))) {
      if (p.steps.size() >= kMaxPipelineSteps)
        throw cli::InputError(where(path, node) + ": more than " + std::to_string(kMaxPipelineSteps) +
                              " steps (the limit of a pipeline)");
      p.steps.push_back(step_from_json(p, expanded, where(path, node)));
    }
  }
  if (const auto* reports = table["reports"].as_array()) {
    for (const auto& node : *reports) {
      if (!node.as_table()) throw cli::InputError(where(path, node) + ": each [[reports]] entry is a table");
      check_keys(path, *node.as_table(), "[[reports]]", {"id", "kind", "title", "inputs", "options"});
      const nlohmann::json j = to_json(node);
      ReportDefinition r;
      r.id = text_field(j, "id", where(path, node));
      r.kind = text_field(j, "kind", where(path, node));
      r.title = text_field(j, "title", where(path, node), r.id);
      if (r.id.empty() || r.kind.empty()) throw cli::InputError(where(path, node) + ": a report needs id and kind");
      check_file_name(where(path, node) + ": report id", r.id);
      const nlohmann::json inputs = j.value("inputs", nlohmann::json::object());
      if (!inputs.is_object()) throw cli::InputError(where(path, node) + ": report inputs must be a table");
      for (const auto& [label, source] : inputs.items()) {
        if (!source.is_string() || !p.find(source.get<std::string>()))
          throw cli::InputError(where(path, node) + ": report input '" + label + "' must name a step");
        r.inputs.emplace_back(label, source.get<std::string>());
      }
      r.options = j.value("options", nlohmann::json::object());
      if (!r.options.is_object()) throw cli::InputError(where(path, node) + ": report options must be a table");
      p.reports.push_back(std::move(r));
    }
  }
  return p;
}

}  // namespace

PipelineDefinition load_pipeline(const std::filesystem::path& path) { return load_pipeline_at_depth(path, 0); }

void check_file_name(const std::string& what, const std::string& name) {
  std::string why;
  if (name.empty()) why = "is empty";
  else if (name.size() > kMaxNameLength) why = "is longer than " + std::to_string(kMaxNameLength) + " characters";
  else if (name[0] == '.') why = "starts with '.'";
  else
    for (const unsigned char c : name)
      if (!(std::isalnum(c) || c == '_' || c == '.' || c == '-')) {
        why = "has a character outside [A-Za-z0-9_.-]";
        break;
      }
  if (!why.empty())
    throw cli::InputError(what + " '" + shown_value(nlohmann::json(name)) + "' " + why +
                          ": names must be 1-" + std::to_string(kMaxNameLength) +
                          " characters of [A-Za-z0-9_.-], not starting with '.' (they name files in the output folder)");
}

void check_pipeline_parameters(const PipelineDefinition& pipeline) {
  for (const auto& step : pipeline.steps) {
    try {
      check_stage_parameters(*find_stage_kind(step.stage), step.parameters);
    } catch (const cli::InputError& e) {
      throw cli::InputError("step " + step.id + ": " + e.what());
    }
  }
}

void apply_override(PipelineDefinition& pipeline, const std::string& assignment) {
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw cli::InputError("--set wants STEP.PARAMETER=VALUE, got '" + assignment + "'");
  const std::string id = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string text = assignment.substr(eq + 1);
  // STEP may hold '*' (any run of characters): '*labeled*.labeler=rover-oracle' sets every
  // labeling step of a figure pipeline at once.
  const auto matches = [](const std::string& pattern, const std::string& name) {
    std::size_t p = 0, n = 0, star = std::string::npos, resume = 0;
    while (n < name.size()) {
      if (p < pattern.size() && pattern[p] == '*') star = p++, resume = n;
      else if (p < pattern.size() && pattern[p] == name[n]) ++p, ++n;
      else if (star != std::string::npos) p = star + 1, n = ++resume;
      else return false;
    }
    while (p < pattern.size() && pattern[p] == '*') ++p;
    return p == pattern.size();
  };
  bool found = false;
  for (auto& step : pipeline.steps) {
    if (step.id != id && (id.find('*') == std::string::npos || !matches(id, step.id))) continue;
    nlohmann::json parameters = step.parameters;
    parameters[key] = parameter_value_from_text(text);
    try {
      check_parameters(step.stage, find_stage_kind(step.stage)->parameters, parameters);
    } catch (const cli::InputError& e) {
      throw cli::InputError("--set " + shown_value(nlohmann::json(assignment)) + ": " + e.what());
    }
    step.parameters = std::move(parameters);
    found = true;
    if (id.find('*') == std::string::npos) return;
  }
  if (!found) throw cli::InputError("--set: no step '" + id + "' in pipeline " + pipeline.name);
}

}  // namespace explica::pipelines
