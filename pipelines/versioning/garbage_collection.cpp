// The cache's garbage collector (garbage_collection.hpp).
#include "pipelines/versioning/garbage_collection.hpp"

#include <sys/stat.h>

#include <fstream>

#include "formats/dataset_manifest.hpp"
#include "formats/text_file.hpp"
#include "pipelines/versioning/history_log.hpp"
#include "pipelines/versioning/object_store.hpp"
#include "pipelines/versioning/run_cache.hpp"

namespace explica::pipelines::versioning {
namespace {

namespace fs = std::filesystem;

std::string normal(const fs::path& p) {
  std::error_code ec;
  return fs::absolute(p, ec).lexically_normal().string();
}

void keep_folder(const fs::path& folder, bool is_target, const std::string& pipeline, int keep,
                 std::set<std::string>& hashes) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return;
  for (const auto& [id, e] : formats::DatasetManifest::load(folder / "manifest.json").steps)
    if (!e.file_hash.empty()) hashes.insert(e.file_hash);
  const fs::path logs = HistoryLog::folder(folder);
  if (!fs::is_directory(logs, ec)) return;
  for (const auto& file : fs::directory_iterator(logs, ec)) {
    if (file.path().extension() != ".jsonl") continue;
    const std::string name = file.path().stem().string();
    const auto versions = HistoryLog(folder, name).load();
    std::size_t first = 0;
    if (is_target && name == pipeline && keep >= 0 && versions.size() > static_cast<std::size_t>(keep))
      first = versions.size() - static_cast<std::size_t>(keep);
    for (std::size_t k = first; k < versions.size(); ++k)
      for (const auto& [id, s] : versions[k].steps) hashes.insert(s.file_hash);
  }
}

}  // namespace

GcReport collect_garbage(const fs::path& cache, const fs::path& output_dir, const std::string& pipeline, int keep,
                         bool dry_run) {
  std::set<std::string> hashes;
  const std::string target = normal(output_dir);
  keep_folder(output_dir, true, pipeline, keep, hashes);
  std::error_code ec;
  if (fs::is_directory(cache / "roots", ec))
    for (const auto& root : fs::directory_iterator(cache / "roots", ec)) {
      std::string folder;
      try {  // a root names one output folder on its first line; anything else there is no root
        folder = formats::read_text_file(root.path().string(), "cache root", 1 << 16);
      } catch (const formats::TextFileError&) {
        continue;
      }
      folder = folder.substr(0, folder.find('\n'));
      if (folder.empty() || normal(folder) == target) continue;
      keep_folder(folder, false, pipeline, keep, hashes);
    }
  GcReport report;
  ObjectStore store(cache);
  RunCache runs(cache);
  for (const auto& key : runs.keys()) {
    const auto entry = runs.load(key);
    if (entry && hashes.count(entry->file_hash)) continue;
    ++report.entries_removed;
    if (!dry_run) runs.remove(key);
  }
  for (const auto& object : store.list()) {
    if (hashes.count(object.hash)) {
      ++report.objects_kept;
      report.bytes_kept += object.bytes;
      continue;
    }
    // A hard-linked object still linked from an output folder frees nothing; count honestly.
    struct ::stat st {};
    const bool linked = ::stat(store.object_path(object.hash).c_str(), &st) == 0 && st.st_nlink > 1;
    ++report.objects_removed;
    if (!linked) report.bytes_freed += object.bytes;
    if (!dry_run) store.remove(object.hash);
  }
  return report;
}

}  // namespace explica::pipelines::versioning
