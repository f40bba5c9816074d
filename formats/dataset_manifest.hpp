#pragma once
// A dataset's manifest: for each step of a pipeline, the run that made its output (stage run id
// and the identity it hashes), the output's content hash (of its records, from its end marker)
// and its file hash (of every byte: the key of the content-addressed cache).  `explica status`
// compares it with what a run would be now; `explica run` reruns only the steps whose run id
// changed or whose output changed on disk — DVC's model, with the hashes the record files carry.
//
// Written like a record file (formats::replace_file): a temporary beside it, write, fsync,
// checked close, rename, fsync of the folder.  On any failure (a full disk) the
// temporary is removed and the old manifest stays as it was, so a failed run never leaves an
// empty or half manifest that every later `status` would choke on.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace explica::formats {

struct ManifestEntry {
  std::string stage;
  int stage_version = 0;
  std::string run_id;        // hash of the identity (stage, version, parameters, input content hashes)
  std::string output;        // path relative to the manifest's folder
  std::string content_hash;  // of the output's records, from its end marker
  std::uint64_t record_count = 0;
  double seconds = 0;        // how long the run took (informational; not part of any hash)
  std::string file_hash;     // of the output's bytes (the cache's object name); empty in old manifests
  std::string identity;      // the JSON the run id hashes (status explains a change with it); may be empty
  std::string execution;     // JSON: how the last run was executed (run --slurm: job ids, nodes, attempts,
                             // elapsed, peak memory; informational, never hashed); may be empty
};

struct DatasetManifest {
  std::string pipeline;
  std::map<std::string, ManifestEntry> steps;  // step id -> entry

  static DatasetManifest load(const std::filesystem::path& path);  // empty manifest when absent
  // The manifest in `text`; `source` names it in messages.  Fields have exact JSON types
  // (formats/json_fields.hpp): "stage_version": 1.5 is damage, not version 1.  Throws
  // std::runtime_error "SOURCE: field 'steps.ID.FIELD' must be ..., found ... (not a dataset
  // manifest)".
  static DatasetManifest parse(std::string_view text, const std::string& source);
  void save(const std::filesystem::path& path) const;
};

}  // namespace explica::formats
