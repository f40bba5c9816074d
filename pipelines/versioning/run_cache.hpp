#pragma once
// The run cache (DVC's run-cache): for every step run a cache has seen, which object it made.
// Keyed by the step's run id together with the pipeline and step names, since a record file's
// header names the pipeline and step that made it: two pipelines running the same stage on the
// same inputs make different bytes, and a restore must give exactly the bytes a rerun would.
// CACHE/runs/XX/KEY.json, one small JSON file an entry, written atomically; never changed once
// written (the same key always names the same output: runs are deterministic).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace explica::pipelines::versioning {

struct RunCacheEntry {
  std::string run_id;
  std::string pipeline;
  std::string step;
  std::string stage;
  int stage_version = 0;
  std::string file_hash;     // the object
  std::string content_hash;  // of its records (what downstream run ids hash)
  std::uint64_t record_count = 0;
  std::string identity;      // the JSON the run id hashes
};

class RunCache {
 public:
  explicit RunCache(std::filesystem::path root);

  static std::string key(const std::string& run_id, const std::string& pipeline, const std::string& step);
  std::filesystem::path entry_path(const std::string& key) const;

  std::optional<RunCacheEntry> find(const std::string& run_id, const std::string& pipeline,
                                    const std::string& step) const;
  // A damaged entry (not JSON, a field of the wrong JSON type: "stage_version": 1.5 is damage,
  // not version 1) is as if absent: the step reruns.
  std::optional<RunCacheEntry> load(const std::string& key) const;
  // An entry's text; throws formats::JsonFieldError naming `source` and the field.
  static RunCacheEntry parse_entry(std::string_view text, const std::string& source);
  void put(const RunCacheEntry& entry) const;
  // Copies entry `key` of `from` here unless present (push and pull); true when copied.
  bool copy_from(const RunCache& from, const std::string& key) const;
  void remove(const std::string& key) const;
  std::vector<std::string> keys() const;

 private:
  std::filesystem::path root_;
};

}  // namespace explica::pipelines::versioning
