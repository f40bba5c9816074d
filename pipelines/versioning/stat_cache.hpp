#pragma once
// The stat cache of an output folder (OUT/.explica/stat-cache.json), as git's index: for each
// output file the size, mtime (ns), inode and device it had when its bytes were last hashed,
// and that hash.  `status` and `run` trust the hash while the file's stat still matches, so
// they notice any change to an output (a flipped byte changes the mtime) without reading every
// byte on every call; `status --verify` reads every byte anyway.
//
// Racy entries, as git's: file timestamps tick coarsely (a few ms on Linux), so a file written
// again within the same tick after it was hashed keeps its mtime.  An entry whose mtime is less
// than 100 ms before the moment it was hashed is not trusted; the next look reads the file again
// (by then the entry is old enough and is trusted from then on).
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

namespace explica::pipelines::versioning {

class StatCache {
 public:
  explicit StatCache(std::filesystem::path file);  // a missing or damaged cache counts as empty

  // The file hash of `path` (file_hash.hpp): remembered while its stat matches, else read (and
  // remembered).  `verify` always reads.  Empty when the file does not exist.
  std::string hash(const std::filesystem::path& path, bool verify = false);
  // After writing or restoring `path` with bytes hashing to `hash`.
  void record(const std::filesystem::path& path, const std::string& hash);
  // Writes the cache if it changed (atomically); errors are ignored: it is only a cache.
  void save();

  struct Entry {
    std::uintmax_t size = 0;
    std::int64_t mtime_ns = 0;
    std::uint64_t inode = 0;
    std::uint64_t device = 0;
    std::int64_t hashed_ns = 0;  // when the bytes were hashed
    std::string hash;
  };
  // The entries of a cache's text: a damaged text is empty, an entry of the wrong shape or with
  // a field of the wrong JSON type (formats/json_fields.hpp) is left out.
  static std::map<std::string, Entry> parse(std::string_view text, const std::string& source);

 private:
  bool remember(const std::string& key, const std::filesystem::path& path, const std::string& hash);

  std::filesystem::path file_;
  std::map<std::string, Entry> entries_;
  bool changed_ = false;
  std::mutex mutex_;
};

}  // namespace explica::pipelines::versioning
