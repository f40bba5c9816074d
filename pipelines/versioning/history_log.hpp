#pragma once
// A pipeline's history: each run that changed the dataset appends a version to
// OUT/.explica/log/PIPELINE.jsonl (one JSON object a line): its number, time, what each step
// did (ran, restored, up to date), each step's run id, parameters, output hashes and record
// count, and the parameter changes since the version before.  `explica log`, `diff`, `checkout`
// and `gc --keep N` read it; the objects it names are in the content-addressed cache.
// A run that changes nothing (every step up to date, the same outputs) appends no version.
// Rewritten whole through formats::replace_file on each append: an interrupted append leaves
// the log as it was.  Should a torn last line appear anyway (a crash on a file system that
// keeps a half rename, a copy cut short), the rule of formats/json_lines.hpp holds: it is
// dropped with a warning naming the file and the next append leaves it out; damage on any
// other line is cli::InputError with file:line.  `explica run` reads the log before any step
// runs (HistoryLog::read), so a damaged log stops the run before it does any work.  Fields have exact
// JSON types (formats/json_fields.hpp): "version": 2.5 is damage, not version 2.
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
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
  nlohmann::json execution;  // how a step that ran was executed (the manifest's "execution"), or null
};

struct Version {
  int number = 0;
  std::string time;  // UTC, ISO 8601
  std::string pipeline;
  std::map<std::string, VersionStep> steps;
  std::vector<std::string> changes;  // "model.c2 1.0 → 0.5"
};

// A log's text as read: its versions, and what was dropped.
struct HistoryText {
  std::vector<Version> versions;
  std::string warning;          // non-empty when a torn last line was dropped (names the file)
  std::size_t kept_bytes = 0;   // the bytes of the complete lines
  bool missing_newline = false; // the last complete line has no '\n'
};

class HistoryLog {
 public:
  HistoryLog(const std::filesystem::path& output_dir, const std::string& pipeline);
  static std::filesystem::path folder(const std::filesystem::path& output_dir);

  // Oldest first; prints the torn-line warning on stderr; throws cli::InputError on a damaged
  // line (file:line).
  std::vector<Version> load() const;
  // The same without printing (the caller reports history.warning).
  HistoryText read() const;
  // Parses a log's text; `source` names it in messages.
  static HistoryText parse(std::string_view text, const std::string& source);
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
