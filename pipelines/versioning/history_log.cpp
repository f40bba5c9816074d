// The history log (history_log.hpp).
#include "pipelines/versioning/history_log.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "formats/dataset_manifest.hpp"
#include "formats/json_fields.hpp"
#include "formats/json_lines.hpp"
#include "formats/output_files.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines::versioning {
namespace {

namespace fs = std::filesystem;

nlohmann::json to_json(const Version& v) {
  nlohmann::json steps = nlohmann::json::object();
  for (const auto& [id, s] : v.steps)
    steps[id] = {{"stage", s.stage},         {"stage_version", s.stage_version}, {"run_id", s.run_id},
                 {"output", s.output},       {"file_hash", s.file_hash},         {"content_hash", s.content_hash},
                 {"record_count", s.record_count}, {"action", s.action},         {"parameters", s.parameters}};
  for (const auto& [id, s] : v.steps)
    if (s.execution.is_object()) steps[id]["execution"] = s.execution;
  return {{"version", v.number}, {"time", v.time}, {"pipeline", v.pipeline}, {"steps", steps}, {"changes", v.changes}};
}

using Fields = formats::JsonFields<nlohmann::json>;

Version from_json(const nlohmann::json& j, const std::string& where) {
  const Fields f(j, where);
  Version v;
  v.number = f.int_field("version", 1);
  v.time = f.string("time");
  v.pipeline = f.string("pipeline");
  const Fields steps = f.object("steps");
  for (const auto& [id, value] : steps.json().items()) {
    const Fields s = steps.object(id);
    const nlohmann::json* parameters = s.find("parameters");
    if (parameters && !parameters->is_object())
      throw formats::JsonFieldError(s.name("parameters") + " must be an object, found " + formats::json_found(*parameters));
    const nlohmann::json* execution = s.find("execution");
    if (execution && !execution->is_object())
      throw formats::JsonFieldError(s.name("execution") + " must be an object, found " + formats::json_found(*execution));
    v.steps[id] = VersionStep{s.string("stage"),       s.int_field("stage_version"),
                              s.string("run_id"),      s.string("output"),
                              s.string("file_hash"),   s.string("content_hash"),
                              s.unsigned_integer("record_count"), s.string("action"),
                              parameters ? *parameters : nlohmann::json::object(),
                              execution ? *execution : nlohmann::json()};
  }
  v.changes = f.strings_or_empty("changes");
  return v;
}

std::string read_all(const fs::path& path) {
  std::error_code error;
  if (fs::is_directory(path, error)) throw cli::InputError(path.string() + ": is a folder, not a history log");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (fs::exists(path, error)) throw cli::InputError(path.string() + ": cannot open for reading");
    return {};  // no history yet
  }
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

HistoryLog::HistoryLog(const fs::path& output_dir, const std::string& pipeline)
    : path_(folder(output_dir) / (pipeline + ".jsonl")) {}

fs::path HistoryLog::folder(const fs::path& output_dir) { return output_dir / ".explica" / "log"; }

HistoryText HistoryLog::parse(std::string_view text, const std::string& source) {
  HistoryText out;
  const formats::JsonLinesText split = formats::split_json_lines(text);
  out.warning = formats::torn_line_warning(source, split);
  out.kept_bytes = split.kept_bytes;
  out.missing_newline = split.missing_newline;
  for (std::size_t k = 0; k < split.lines.size(); ++k) {
    if (split.lines[k].empty()) continue;
    const std::string where = source + ":" + std::to_string(k + 1) + ": ";
    try {
      out.versions.push_back(from_json(formats::parse_json_text(split.lines[k], where), where));
    } catch (const formats::JsonFieldError& e) {
      throw cli::InputError(std::string(e.what()) + " (not a history entry)");
    }
  }
  return out;
}

HistoryText HistoryLog::read() const { return parse(read_all(path_), path_.string()); }

std::vector<Version> HistoryLog::load() const {
  HistoryText history = read();
  if (!history.warning.empty()) std::fprintf(stderr, "warning: %s\n", history.warning.c_str());
  return std::move(history.versions);
}

int HistoryLog::append(Version version) const {
  const std::string old = read_all(path_);
  const HistoryText history = parse(old, path_.string());
  const auto& versions = history.versions;
  if (!versions.empty()) {
    bool same = versions.back().steps.size() == version.steps.size();
    for (const auto& [id, s] : version.steps) {
      const auto it = versions.back().steps.find(id);
      same = same && it != versions.back().steps.end() && it->second.file_hash == s.file_hash &&
             it->second.run_id == s.run_id;
    }
    if (same) return 0;
  }
  version.number = versions.empty() ? 1 : versions.back().number + 1;
  // The complete lines as they were; a torn tail is left out, so the new line starts clean.
  std::string text = old.substr(0, history.kept_bytes);
  if (history.missing_newline) text += '\n';
  text += to_json(version).dump() + "\n";
  fs::create_directories(path_.parent_path());
  formats::replace_file(path_, text);
  return version.number;
}

const Version& find_version(const std::vector<Version>& versions, const std::string& text, const std::string& pipeline) {
  if (versions.empty()) throw cli::InputError("pipeline " + pipeline + " has no versions yet (explica run makes them)");
  int n = 0;
  try {
    std::size_t used = 0;
    n = std::stoi(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw cli::InputError("version '" + text + "': must be a number from explica log " + pipeline + " (or -1 for the newest)");
  }
  if (n < 0 && -n <= static_cast<int>(versions.size())) return versions[versions.size() - static_cast<std::size_t>(-n)];
  for (const auto& v : versions)
    if (v.number == n) return v;
  throw cli::InputError("pipeline " + pipeline + " has no version " + text + " (versions " +
                        std::to_string(versions.front().number) + " to " + std::to_string(versions.back().number) + ")");
}

}  // namespace explica::pipelines::versioning
