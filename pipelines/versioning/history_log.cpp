// The history log (history_log.hpp).
#include "pipelines/versioning/history_log.hpp"

#include <fstream>
#include <iterator>
#include <sstream>

#include "formats/dataset_manifest.hpp"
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
  return {{"version", v.number}, {"time", v.time}, {"pipeline", v.pipeline}, {"steps", steps}, {"changes", v.changes}};
}

Version from_json(const nlohmann::json& j) {
  Version v;
  v.number = j.at("version").get<int>();
  v.time = j.at("time").get<std::string>();
  v.pipeline = j.at("pipeline").get<std::string>();
  for (const auto& [id, s] : j.at("steps").items())
    v.steps[id] = VersionStep{s.at("stage").get<std::string>(),        s.at("stage_version").get<int>(),
                              s.at("run_id").get<std::string>(),       s.at("output").get<std::string>(),
                              s.at("file_hash").get<std::string>(),    s.at("content_hash").get<std::string>(),
                              s.at("record_count").get<std::uint64_t>(), s.at("action").get<std::string>(),
                              s.value("parameters", nlohmann::json::object())};
  v.changes = j.value("changes", std::vector<std::string>{});
  return v;
}

}  // namespace

HistoryLog::HistoryLog(const fs::path& output_dir, const std::string& pipeline)
    : path_(folder(output_dir) / (pipeline + ".jsonl")) {}

fs::path HistoryLog::folder(const fs::path& output_dir) { return output_dir / ".explica" / "log"; }

std::vector<Version> HistoryLog::load() const {
  std::vector<Version> out;
  std::ifstream in(path_);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      out.push_back(from_json(nlohmann::json::parse(line)));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path_.string() + ":" + std::to_string(number) + ": not a history entry: " + e.what());
    }
  }
  return out;
}

int HistoryLog::append(Version version) const {
  const auto versions = load();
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
  std::string text;
  {
    std::ifstream in(path_, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  if (!text.empty() && text.back() != '\n') text += '\n';
  text += to_json(version).dump() + "\n";
  fs::create_directories(path_.parent_path());
  formats::write_file_atomically(path_, text);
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
