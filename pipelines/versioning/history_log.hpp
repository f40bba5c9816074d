#pragma once
// A pipeline's history: each run that changed the dataset appends a version to
// OUT/.explica/log/PIPELINE.jsonl (one JSON object a line): its number, time, what each step
// did (ran, restored, up to date), each step's run id, parameters, output hashes and record
// count, and the parameter changes since the version before.  `explica log`, `diff`, `checkout`
// and `gc --keep N` read it; the objects it names are in the content-addressed cache.
// A run that changes nothing (every step up to date, the same outputs) appends no version.
// Rewritten whole through write_file_atomically on each append: an interrupted append leaves
// the log as it was.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "formats/json_view.hpp"

namespace explica::pipelines::versioning {

struct VersionStep {
  std::string stage;
  int stage_version = 0;
  std::string run_id;
  std::string output;        // relative to the output folder
  std::string file_hash;
  std::string content_hash;
  std::uint64_t record_count = 0;
  std::string action;        // ran, restored, up to date
  nlohmann::json parameters = nlohmann::json::object();  // the identity's parameters
};

struct Version {
  int number = 0;
  std::string time;  // UTC, ISO 8601
  std::string pipeline;
  std::map<std::string, VersionStep> steps;
  std::vector<std::string> changes;  // "model.c2 1.0 → 0.5"
};

class HistoryLog {
 public:
  HistoryLog(const std::filesystem::path& output_dir, const std::string& pipeline);
  static std::filesystem::path folder(const std::filesystem::path& output_dir);

  std::vector<Version> load() const;  // oldest first; throws on a damaged line (file:line)
  // Appends `version` numbered one past the last, unless its outputs are the last version's;
  // returns its number, or 0 when nothing was appended.
  int append(Version version) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Version `text` ("3", or "-1" for the newest, "-2" the one before) of `versions`; throws
// cli::InputError naming what exists.
const Version& find_version(const std::vector<Version>& versions, const std::string& text, const std::string& pipeline);

}  // namespace explica::pipelines::versioning
