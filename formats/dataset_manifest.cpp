#include "formats/dataset_manifest.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include <unistd.h>

namespace explica::formats {

DatasetManifest DatasetManifest::load(const std::filesystem::path& path) {
  DatasetManifest manifest;
  std::ifstream in(path);
  if (!in) return manifest;
  nlohmann::json j;
  try {
    in >> j;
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
  const auto temporary = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << j.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace explica::formats
