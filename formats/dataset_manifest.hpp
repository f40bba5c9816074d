#pragma once
// A dataset's manifest: for each step of a pipeline, the run that made its output (stage run id)
// and the output's content hash.  `explica status` compares it with what a run would be now;
// `explica run` reruns only the steps whose run id changed — DVC's model, with the hashes the
// record files already carry.  Written atomically (temporary file + rename).
#include <filesystem>
#include <map>
#include <string>

namespace explica::formats {

struct ManifestEntry {
  std::string stage;
  int stage_version = 0;
  std::string run_id;        // hash of (stage, version, parameters, input content hashes)
  std::string output;        // path relative to the manifest's folder
  std::string content_hash;  // of the output, from its end marker
  std::uint64_t record_count = 0;
  double seconds = 0;        // how long the run took (informational; not part of any hash)
};

struct DatasetManifest {
  std::string pipeline;
  std::map<std::string, ManifestEntry> steps;  // step id -> entry

  static DatasetManifest load(const std::filesystem::path& path);  // empty manifest when absent
  void save(const std::filesystem::path& path) const;
};

}  // namespace explica::formats
