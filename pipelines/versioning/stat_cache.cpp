// The stat cache (stat_cache.hpp): a JSON object path -> [size, mtime_ns, inode, device,
// hashed_ns, hash], written like a manifest.
#include "pipelines/versioning/stat_cache.hpp"

#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "formats/dataset_manifest.hpp"
#include "formats/json_fields.hpp"
#include "formats/output_files.hpp"
#include "pipelines/versioning/file_hash.hpp"

namespace explica::pipelines::versioning {
namespace {

constexpr std::int64_t kRacyNs = 100'000'000;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string key_of(const std::filesystem::path& path) {
  std::error_code ignored;
  return std::filesystem::absolute(path, ignored).lexically_normal().string();
}

}  // namespace

StatCache::StatCache(std::filesystem::path file) : file_(std::move(file)) {
  std::ifstream in(file_);
  if (!in) return;
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  entries_ = parse(text, file_.string());
}

std::map<std::string, StatCache::Entry> StatCache::parse(std::string_view text, const std::string& source) {
  std::map<std::string, Entry> entries;
  nlohmann::json j;
  try {
    j = formats::parse_json_text(text, source + ": ", 8);
  } catch (const formats::JsonFieldError&) {
    return entries;  // damaged: start afresh (it is only a cache)
  }
  if (!j.is_object()) return entries;
  for (const auto& [path, e] : j.items()) {
    // An entry of the wrong shape or with a field of the wrong JSON type (a real where an
    // integer is meant: 1234.5 is not the size 1234) is dropped: the file is hashed again.
    if (!e.is_array() || e.size() != 6) continue;
    try {
      const std::string name = source + ": " + path;
      entries[path] = Entry{formats::json_unsigned(e[0], name + "[0]"), formats::json_integer(e[1], name + "[1]"),
                            formats::json_unsigned(e[2], name + "[2]"), formats::json_unsigned(e[3], name + "[3]"),
                            formats::json_integer(e[4], name + "[4]"), formats::json_string(e[5], name + "[5]")};
    } catch (const formats::JsonFieldError&) {
    }
  }
  return entries;
}

bool StatCache::remember(const std::string& key, const std::filesystem::path& path, const std::string& hash) {
  struct ::stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  entries_[key] = Entry{static_cast<std::uintmax_t>(st.st_size),
                        std::int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec,
                        static_cast<std::uint64_t>(st.st_ino), static_cast<std::uint64_t>(st.st_dev), now_ns(), hash};
  changed_ = true;
  return true;
}

std::string StatCache::hash(const std::filesystem::path& path, bool verify) {
  const std::string key = key_of(path);
  {
    std::lock_guard lock(mutex_);
    struct ::stat st {};
    if (::stat(path.c_str(), &st) != 0) {
      if (entries_.erase(key)) changed_ = true;
      return {};
    }
    const auto it = entries_.find(key);
    if (!verify && it != entries_.end()) {
      const Entry& e = it->second;
      const std::int64_t mtime = std::int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
      if (e.size == static_cast<std::uintmax_t>(st.st_size) && e.mtime_ns == mtime &&
          e.inode == static_cast<std::uint64_t>(st.st_ino) && e.device == static_cast<std::uint64_t>(st.st_dev) &&
          e.hashed_ns - e.mtime_ns >= kRacyNs)
        return e.hash;
    }
  }
  const std::string h = file_hash(path);  // outside the lock: other steps may hash meanwhile
  std::lock_guard lock(mutex_);
  if (!h.empty()) remember(key, path, h);
  return h;
}

void StatCache::record(const std::filesystem::path& path, const std::string& hash) {
  std::lock_guard lock(mutex_);
  remember(key_of(path), path, hash);
}

void StatCache::save() {
  std::lock_guard lock(mutex_);
  if (!changed_) return;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [path, e] : entries_) j[path] = {e.size, e.mtime_ns, e.inode, e.device, e.hashed_ns, e.hash};
  try {
    std::filesystem::create_directories(file_.parent_path());
    formats::replace_file(file_, j.dump() + "\n");
    changed_ = false;
  } catch (const std::exception&) {
    // Only a cache: the next call reads the files again.
  }
}

}  // namespace explica::pipelines::versioning
