#include "pipelines/pipeline_definition.hpp"

#include <toml++/toml.h>

#include <functional>

#include "pipelines/command_registry.hpp"
#include "pipelines/stage_catalog.hpp"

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
  throw cli::InputError("unsupported TOML value (dates are not parameters)");
}

std::string where(const std::filesystem::path& file, const toml::node& node) {
  const auto& s = node.source().begin;
  return file.string() + ":" + std::to_string(s.line) + ":" + std::to_string(s.column);
}

// One [[steps]] entry expands to this many steps at most, and a pipeline has this many steps at
// most: the product of a few foreach arrays grows fast, and a typo in one must end in an error,
// not in memory exhaustion (the figure pipelines have a few dozen steps).
constexpr std::size_t kMaxForeachSteps = 1000;
constexpr std::size_t kMaxPipelineSteps = 10000;

// `foreach = { level = [1, 2], templates = ["paper", "ours"] }` makes one step per combination,
// with "{level}" and "{templates}" replaced in every string of the step; a string that is just
// "{level}" takes the value itself (so numbers stay numbers).
std::vector<nlohmann::json> expand_foreach(const nlohmann::json& step, const std::string& location) {
  if (!step.contains("foreach")) return {step};
  const nlohmann::json& loops = step["foreach"];
  if (!loops.is_object() || loops.empty()) throw cli::InputError(location + ": foreach must be a table of arrays");
  std::vector<nlohmann::json> combos{nlohmann::json::object()};
  for (const auto& [name, values] : loops.items()) {
    if (!values.is_array() || values.empty()) throw cli::InputError(location + ": foreach." + name + " must be a non-empty array");
    if (combos.size() * values.size() > kMaxForeachSteps)
      throw cli::InputError(location + ": foreach makes more than " + std::to_string(kMaxForeachSteps) +
                            " steps (the product of its array lengths)");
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

StepDefinition step_from_json(const PipelineDefinition& p, const nlohmann::json& j, const std::string& location) {
  StepDefinition step;
  step.id = j.value("id", "");
  step.stage = j.value("stage", "");
  if (step.id.empty() || step.stage.empty()) throw cli::InputError(location + ": a step needs id and stage");
  if (p.find(step.id)) throw cli::InputError(location + ": step id '" + step.id + "' used twice");
  const StageKind* kind = find_stage_kind(step.stage);
  if (!kind) throw cli::InputError(location + ": unknown stage '" + step.stage + "' (explica stages lists them)");
  step.output = j.value("output", step.id + ".rec");
  step.parameters = j.value("parameters", nlohmann::json::object());
  const nlohmann::json inputs = j.value("inputs", nlohmann::json::object());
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

// A pipeline may include one that includes another; deeper than this is a loop (a file that
// includes itself, or two that include each other), refused instead of recursing without end.
constexpr int kMaxIncludeDepth = 16;

PipelineDefinition load_pipeline_included(const std::filesystem::path& path, int depth);

}  // namespace

PipelineDefinition load_pipeline(const std::filesystem::path& path) { return load_pipeline_included(path, 0); }

namespace {

PipelineDefinition load_pipeline_included(const std::filesystem::path& path, int depth) {
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw cli::InputError(path.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                          std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  PipelineDefinition p;
  // include = "other.toml": start from that pipeline's steps and dataset folder, so a pipeline can
  // report on another's data (cost reports on fig6's plans) without repeating or rerunning it.
  if (const auto include = table["include"].value<std::string>()) {
    if (depth >= kMaxIncludeDepth)
      throw cli::InputError(path.string() + ": include = \"" + *include + "\" nests more than " +
                            std::to_string(kMaxIncludeDepth) + " pipelines deep (does a pipeline include itself?)");
    p = load_pipeline_included(path.parent_path() / *include, depth + 1);
    p.reports.clear();
    p.report_page.clear();
  }
  p.source = path;
  p.name = table["name"].value_or(path.stem().string());
  p.description = table["description"].value_or(p.description);
  p.output_dir = table["output_dir"].value_or(p.output_dir.empty() ? "out/" + p.name : p.output_dir.string());
  if (p.report_page.empty()) p.report_page = p.name + "-report.md";
  const auto* steps = table["steps"].as_array();
  if ((!steps || steps->empty()) && p.steps.empty()) throw cli::InputError(path.string() + ": a pipeline needs [[steps]]");
  if (steps) for (const auto& node : *steps) {
    if (!node.as_table()) throw cli::InputError(where(path, node) + ": each [[steps]] entry is a table");
    for (const auto& expanded : expand_foreach(to_json(node), where(path, node))) {
      if (p.steps.size() >= kMaxPipelineSteps)
        throw cli::InputError(where(path, node) + ": a pipeline has at most " + std::to_string(kMaxPipelineSteps) +
                              " steps");
      p.steps.push_back(step_from_json(p, expanded, where(path, node)));
    }
  }
  if (const auto* reports = table["reports"].as_array()) {
    for (const auto& node : *reports) {
      if (!node.as_table()) throw cli::InputError(where(path, node) + ": each [[reports]] entry is a table");
      const nlohmann::json j = to_json(node);
      ReportDefinition r;
      r.id = j.value("id", "");
      r.kind = j.value("kind", "");
      r.title = j.value("title", r.id);
      if (r.id.empty() || r.kind.empty()) throw cli::InputError(where(path, node) + ": a report needs id and kind");
      const nlohmann::json inputs = j.value("inputs", nlohmann::json::object());
      for (const auto& [label, source] : inputs.items()) {
        if (!source.is_string() || !p.find(source.get<std::string>()))
          throw cli::InputError(where(path, node) + ": report input '" + label + "' must name a step");
        r.inputs.emplace_back(label, source.get<std::string>());
      }
      r.options = j.value("options", nlohmann::json::object());
      p.reports.push_back(std::move(r));
    }
  }
  return p;
}

}  // namespace

void apply_override(PipelineDefinition& pipeline, const std::string& assignment) {
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw cli::InputError("--set wants STEP.PARAMETER=VALUE, got '" + assignment + "'");
  const std::string id = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string text = assignment.substr(eq + 1);
  for (auto& step : pipeline.steps) {
    if (step.id != id) continue;
    step.parameters[key] = nlohmann::json::parse(text, nullptr, false).is_discarded() ? nlohmann::json(text)
                                                                                       : nlohmann::json::parse(text);
    return;
  }
  throw cli::InputError("--set: no step '" + id + "' in pipeline " + pipeline.name);
}

}  // namespace explica::pipelines
