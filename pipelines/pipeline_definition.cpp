#include "pipelines/pipeline_definition.hpp"

#include <toml++/toml.h>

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

PipelineDefinition load_pipeline(const std::filesystem::path& path) {
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw cli::InputError(path.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                          std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  PipelineDefinition p;
  p.source = path;
  p.name = table["name"].value_or(path.stem().string());
  p.description = table["description"].value_or(std::string{});
  p.output_dir = table["output_dir"].value_or("out/" + p.name);
  const auto* steps = table["steps"].as_array();
  if (!steps || steps->empty()) throw cli::InputError(path.string() + ": a pipeline needs [[steps]]");
  for (const auto& node : *steps) {
    const auto* t = node.as_table();
    if (!t) throw cli::InputError(where(path, node) + ": each [[steps]] entry is a table");
    StepDefinition step;
    step.id = (*t)["id"].value_or(std::string{});
    step.stage = (*t)["stage"].value_or(std::string{});
    if (step.id.empty() || step.stage.empty()) throw cli::InputError(where(path, node) + ": a step needs id and stage");
    if (p.find(step.id)) throw cli::InputError(where(path, node) + ": step id '" + step.id + "' used twice");
    const StageKind* kind = find_stage_kind(step.stage);
    if (!kind) throw cli::InputError(where(path, node) + ": unknown stage '" + step.stage + "' (explica stages lists them)");
    step.output = (*t)["output"].value_or(step.id + ".rec");
    if (const auto* params = (*t)["parameters"].as_table()) step.parameters = to_json(*params);
    else step.parameters = nlohmann::json::object();
    if (const auto* inputs = (*t)["inputs"].as_table()) {
      for (const auto& [role, value] : *inputs) {
        const auto text = value.value<std::string>();
        if (!text) throw cli::InputError(where(path, value) + ": input '" + std::string(role.str()) + "' must be a string");
        if (text->rfind("file:", 0) != 0 && !p.find(*text))
          throw cli::InputError(where(path, value) + ": input '" + std::string(role.str()) + "' names step '" + *text +
                                "', which is not an earlier step");
        step.inputs.emplace(std::string(role.str()), *text);
      }
    }
    for (const auto& role : kind->inputs)
      if (!role.optional && !step.inputs.count(role.role))
        throw cli::InputError(where(path, node) + ": stage " + kind->name + " needs input '" + role.role + "'");
    for (const auto& [role, source] : step.inputs) {
      bool known = false;
      for (const auto& r : kind->inputs) known = known || r.role == role;
      if (!known) throw cli::InputError(where(path, node) + ": stage " + kind->name + " has no input '" + role + "'");
    }
    p.steps.push_back(std::move(step));
  }
  return p;
}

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
