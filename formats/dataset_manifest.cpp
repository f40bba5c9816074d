#include "formats/dataset_manifest.hpp"

#include <cerrno>
#include <fstream>
#include <iterator>
#include <system_error>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "formats/bounded_text.hpp"
#include "formats/json_fields.hpp"
#include "formats/output_files.hpp"

namespace explica::formats {

DatasetManifest DatasetManifest::load(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return DatasetManifest{};
  // A manifest lists one entry a step: a few hundred bytes each.  Bound what a damaged or
  // hostile one can make the parser hold.
  constexpr std::size_t kMaxManifestBytes = 64u << 20;
  std::error_code size_error;
  const auto size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxManifestBytes)
    throw std::runtime_error(path.string() + ": not a dataset manifest: larger than 64 MiB");
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  return parse(text, path.string());
}

DatasetManifest DatasetManifest::parse(std::string_view text, const std::string& source) {
  DatasetManifest manifest;
  const std::string where = source + ": ";
  try {
    const nlohmann::json j = parse_json_text(text, where, 64);
    const JsonFields<nlohmann::json> f(j, where);
    manifest.pipeline = f.string_or("pipeline", "");
    const auto steps = f.object("steps");
    for (const auto& [id, value] : steps.json().items()) {
      const auto e = steps.object(id);
      ManifestEntry entry;
      entry.stage = e.string("stage");
      entry.stage_version = e.int_field("stage_version");
      entry.run_id = e.string("run_id");
      entry.output = e.string("output");
      entry.content_hash = e.string("content_hash");
      entry.record_count = e.unsigned_or("record_count", 0);
      entry.seconds = e.number_or("seconds", 0.0);
      entry.file_hash = e.string_or("file_hash", "");
      if (const auto* identity = e.find("identity")) entry.identity = identity->dump();
      if (const auto* execution = e.find("execution")) entry.execution = execution->dump();
      manifest.steps.emplace(id, std::move(entry));
    }
  } catch (const JsonFieldError& e) {
    throw std::runtime_error(std::string(e.what()) + " (not a dataset manifest)");
  }
  return manifest;
}

void DatasetManifest::save(const std::filesystem::path& path) const {
  nlohmann::json j;
  j["pipeline"] = pipeline;
  j["steps"] = nlohmann::json::object();
  for (const auto& [id, e] : steps) {
    auto& s = j["steps"][id];
    s = {{"stage", e.stage},   {"stage_version", e.stage_version}, {"run_id", e.run_id},
         {"output", e.output}, {"content_hash", e.content_hash},   {"record_count", e.record_count},
         {"seconds", e.seconds}};
    if (!e.file_hash.empty()) s["file_hash"] = e.file_hash;
    if (!e.identity.empty()) s["identity"] = nlohmann::json::parse(e.identity, nullptr, false);
    if (!e.execution.empty()) s["execution"] = nlohmann::json::parse(e.execution, nullptr, false);
  }
  replace_file(path, j.dump(2) + "\n");
}

}  // namespace explica::formats
