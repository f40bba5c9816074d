// Lineage from the record files' headers (lineage.hpp).
#include "pipelines/runner/lineage.hpp"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "formats/json_fields.hpp"
#include "formats/record_file_reader.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines::versioning {
namespace {

namespace fs = std::filesystem;

void walk(const PipelineDefinition& p, const std::string& id, const std::string& role, const std::string& expected,
          int depth, std::vector<std::string>& out) {
  const std::string indent(static_cast<std::size_t>(depth) * 2, ' ');
  const std::string via = role.empty() ? "" : role + " <- ";
  if (depth > 64) {
    out.push_back(indent + "... (deeper than 64 levels)");
    return;
  }
  if (id.rfind("file:", 0) == 0) {
    const fs::path path = p.source.parent_path() / id.substr(5);
    std::string hash;
    try {
      hash = formats::RecordFileReader::read_header_and_footer(path).second.content_hash;
    } catch (const std::exception& e) {
      hash = std::string("unreadable: ") + e.what();
    }
    out.push_back(fmt::format("{}{}{} (committed input {}), content {}{}", indent, via, id.substr(5), path.string(), hash,
                              !expected.empty() && expected != hash ? " — differs from what the output was made from " + expected : ""));
    return;
  }
  const StepDefinition* step = p.find(id);
  const fs::path path = p.output_dir / step->output;
  std::optional<MadeBy> made;
  std::string content;
  try {
    const auto [header, footer] = formats::RecordFileReader::read_header_and_footer(path);
    made = made_by(header.parameters);
    content = footer.content_hash;
  } catch (const std::exception& e) {
    out.push_back(fmt::format("{}{}{}: {} not readable ({})", indent, via, id, path.string(), e.what()));
    return;
  }
  std::string note;
  if (!expected.empty() && expected != content) note = " — differs from what the output above was made from " + expected;
  if (!made) {
    out.push_back(fmt::format("{}{}{}: {} content {} (its header names no run){}", indent, via, id, path.string(), content, note));
    return;
  }
  out.push_back(fmt::format("{}{}{}: {} v{}, run {}, content {}, {}{}", indent, via, id, made->stage, made->stage_version,
                            made->run_id, content, path.filename().string(), note));
  if (step->inputs.empty())
    out.push_back(fmt::format("{}  (no inputs: committed parameters {})", indent, made->parameters));
  for (const auto& [r, source] : step->inputs) {
    const auto it = made->inputs.find(r);
    walk(p, source, r, it == made->inputs.end() ? "" : it->second, depth + 1, out);
  }
}

}  // namespace

nlohmann::ordered_json describe_record_file(const std::filesystem::path& path) {
  auto [header, footer] = formats::RecordFileReader::read_header_and_footer(path);
  nlohmann::ordered_json j;
  j["path"] = path.string();
  j["record_type"] = header.record_type;
  j["schema_version"] = header.schema_version;
  j["schema_hash"] = fmt::format("{:016x}", header.schema_hash);
  j["writer_version"] = header.writer_version;
  j["record_count"] = footer.record_count;
  j["payload_bytes"] = footer.payload_bytes;
  j["content_hash"] = footer.content_hash;
  j["parameters"] = nlohmann::ordered_json::parse(header.parameters.empty() ? "{}" : header.parameters, nullptr, false);
  // Lineage: the run that made the file, when a pipeline run made it (its header says so).
  if (const auto made = made_by(header.parameters)) {
    j["made_by"] = {{"pipeline", made->pipeline}, {"step", made->step}, {"run_id", made->run_id},
                    {"stage", made->stage}, {"stage_version", made->stage_version}, {"inputs", made->inputs}};
  }
  return j;
}

std::optional<MadeBy> made_by(const std::string& header_parameters) {
  auto j = nlohmann::json::parse(header_parameters.empty() ? "{}" : header_parameters, nullptr, false);
  // A model's header holds its training report, with the run's identity as text under "run".
  if (j.is_object() && !j.contains("run_id") && j.contains("run") && j["run"].is_string())
    j = nlohmann::json::parse(j["run"].get<std::string>(), nullptr, false);
  if (!j.is_object() || !j.contains("run_id") || !j["run_id"].is_string()) return std::nullopt;
  MadeBy m;
  try {  // exact JSON types (formats/json_fields.hpp): a header of the wrong types names no run
    const formats::JsonFields<nlohmann::json> f(j, "");
    m.pipeline = f.string_or("pipeline", "");
    m.step = f.string_or("step", "");
    m.run_id = f.string("run_id");
    m.stage = f.string_or("stage", "");
    m.stage_version = f.has("stage_version") ? f.int_field("stage_version") : 0;
  } catch (const formats::JsonFieldError&) {
    return std::nullopt;
  }
  if (j.contains("inputs") && j["inputs"].is_object())
    for (const auto& [role, hash] : j["inputs"].items())
      if (hash.is_string()) m.inputs[role] = hash.get<std::string>();
  m.parameters = j.contains("parameters") ? j["parameters"].dump() : "{}";
  return m;
}

std::vector<std::string> lineage(const PipelineDefinition& p, const std::string& step) {
  if (!p.find(step)) throw cli::InputError("pipeline " + p.name + " has no step '" + step + "'");
  std::vector<std::string> out;
  walk(p, step, "", "", 0, out);
  return out;
}

}  // namespace explica::pipelines::versioning
