#include "formats/dataset_manifest.hpp"

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "formats/bounded_text.hpp"
#include "formats/output_files.hpp"

namespace explica::formats {

DatasetManifest DatasetManifest::load(const std::filesystem::path& path) {
  DatasetManifest manifest;
  std::ifstream in(path);
  if (!in) return manifest;
  // A manifest lists one entry a step: a few hundred bytes each.  Bound what a damaged or
  // hostile one can make the parser hold.
  constexpr std::size_t kMaxManifestBytes = 64u << 20;
  std::error_code size_error;
  const auto size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxManifestBytes)
    throw std::runtime_error(path.string() + ": not a dataset manifest: larger than 64 MiB");
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  const std::size_t deep = json_nesting_exceeds(text, 64);
  if (deep != std::string_view::npos)
    throw std::runtime_error(path.string() + ": not a dataset manifest: JSON nested deeper than 64 levels (at byte " +
                             std::to_string(deep) + ")");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
    if (!j.is_object()) throw std::runtime_error(path.string() + ": not a dataset manifest: not a JSON object");
    manifest.pipeline = j.value("pipeline", "");
    for (const auto& [id, e] : j.at("steps").items()) {
      ManifestEntry entry;
      entry.stage = e.at("stage").get<std::string>();
      entry.stage_version = e.at("stage_version").get<int>();
      entry.run_id = e.at("run_id").get<std::string>();
      entry.output = e.at("output").get<std::string>();
      entry.content_hash = e.at("content_hash").get<std::string>();
      entry.record_count = e.value("record_count", std::uint64_t{0});
      entry.seconds = e.value("seconds", 0.0);
      manifest.steps.emplace(id, std::move(entry));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not a dataset manifest: " + e.what());
  }
  return manifest;
}

void DatasetManifest::save(const std::filesystem::path& path) const {
  nlohmann::json j;
  j["pipeline"] = pipeline;
  j["steps"] = nlohmann::json::object();
  for (const auto& [id, e] : steps) {
    j["steps"][id] = {{"stage", e.stage},   {"stage_version", e.stage_version}, {"run_id", e.run_id},
                      {"output", e.output}, {"content_hash", e.content_hash},   {"record_count", e.record_count},
                      {"seconds", e.seconds}};
  }
  check_output_folder(path);
  remove_stale_temporaries(path);
  const auto temporary = temporary_path_for(path).string();
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << j.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace explica::formats
