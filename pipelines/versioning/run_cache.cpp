// The run cache's entries (run_cache.hpp).
#include "pipelines/versioning/run_cache.hpp"

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "formats/content_hash.hpp"
#include "formats/dataset_manifest.hpp"
#include "formats/json_fields.hpp"
#include "formats/output_files.hpp"

namespace explica::pipelines::versioning {
namespace {

namespace fs = std::filesystem;

std::string to_text(const RunCacheEntry& e) {
  nlohmann::json j = {{"run_id", e.run_id},       {"pipeline", e.pipeline},
                      {"step", e.step},           {"stage", e.stage},
                      {"stage_version", e.stage_version}, {"file_hash", e.file_hash},
                      {"content_hash", e.content_hash},   {"record_count", e.record_count}};
  if (!e.identity.empty()) j["identity"] = nlohmann::json::parse(e.identity, nullptr, false);
  return j.dump() + "\n";
}

}  // namespace

RunCache::RunCache(fs::path root) : root_(std::move(root)) {}

std::string RunCache::key(const std::string& run_id, const std::string& pipeline, const std::string& step) {
  return formats::content_hash_hex(run_id + "\n" + pipeline + "\n" + step);
}

fs::path RunCache::entry_path(const std::string& key) const {
  return root_ / "runs" / key.substr(0, 2) / (key.substr(2) + ".json");
}

std::optional<RunCacheEntry> RunCache::load(const std::string& key) const {
  if (key.size() != 32) return std::nullopt;
  std::ifstream in(entry_path(key));
  if (!in) return std::nullopt;
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  try {
    const RunCacheEntry e = parse_entry(text, entry_path(key).string());
    if (RunCache::key(e.run_id, e.pipeline, e.step) != key) return std::nullopt;
    return e;
  } catch (const formats::JsonFieldError&) {
    return std::nullopt;  // damaged: as if absent (the step reruns)
  }
}

RunCacheEntry RunCache::parse_entry(std::string_view text, const std::string& source) {
  const std::string where = source + ": ";
  const auto j = formats::parse_json_text(text, where, 64);
  const formats::JsonFields<nlohmann::json> f(j, where);
  RunCacheEntry e{f.string("run_id"),       f.string("pipeline"),
                  f.string("step"),         f.string("stage"),
                  f.int_field("stage_version"), f.string("file_hash"),
                  f.string("content_hash"), f.unsigned_integer("record_count"),
                  f.has("identity") ? f.at("identity").dump() : std::string()};
  return e;
}

std::optional<RunCacheEntry> RunCache::find(const std::string& run_id, const std::string& pipeline,
                                            const std::string& step) const {
  return load(key(run_id, pipeline, step));
}

void RunCache::put(const RunCacheEntry& entry) const {
  const fs::path path = entry_path(key(entry.run_id, entry.pipeline, entry.step));
  fs::create_directories(path.parent_path());
  formats::replace_file(path, to_text(entry));
}

bool RunCache::copy_from(const RunCache& from, const std::string& key) const {
  if (load(key)) return false;
  const auto entry = from.load(key);
  if (!entry) throw std::runtime_error("run-cache entry " + key + " of " + from.root_.string() + " is missing or damaged");
  put(*entry);
  return true;
}

void RunCache::remove(const std::string& key) const {
  std::error_code ignored;
  fs::remove(entry_path(key), ignored);
}

std::vector<std::string> RunCache::keys() const {
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path runs = root_ / "runs";
  if (!fs::is_directory(runs, ec)) return out;
  for (const auto& dir : fs::directory_iterator(runs, ec)) {
    if (!dir.is_directory(ec)) continue;
    for (const auto& file : fs::directory_iterator(dir.path(), ec)) {
      const std::string name = file.path().filename().string();
      if (name.size() != 35 || file.path().extension() != ".json") continue;
      out.push_back(dir.path().filename().string() + name.substr(0, 30));
    }
  }
  return out;
}

}  // namespace explica::pipelines::versioning
