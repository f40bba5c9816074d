// Glob patterns over the file system through glob(3) (see file_glob.hpp).
#include "formats/file_glob.hpp"

#include <glob.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "formats/text_file.hpp"

namespace explica::formats {

namespace {

// The first folder glob could not read and why (glob(3) calls back without a user pointer).
thread_local std::string failed_folder;
thread_local int failed_errno = 0;

int on_error(const char* folder, int error) {
  // A folder that does not exist holds no match; any other failure (permissions, I/O) stops.
  if (error == ENOENT || error == ENOTDIR) return 0;
  failed_folder = folder;
  failed_errno = error;
  return 1;
}

}  // namespace

FileGlobMatch match_file_glob(const std::string& pattern, const char* what) {
  ::glob_t found{};
  failed_folder.clear();
  failed_errno = 0;
  const int rc = ::glob(pattern.c_str(), GLOB_NOSORT, on_error, &found);
  std::vector<std::string> names;
  if (rc == 0)
    for (std::size_t k = 0; k < found.gl_pathc; ++k) names.emplace_back(found.gl_pathv[k]);
  ::globfree(&found);
  if (rc == GLOB_ABORTED)
    throw FileGlobError(pattern + ": cannot read " + failed_folder + ": " + std::strerror(failed_errno));
  if (rc == GLOB_NOSPACE) throw FileGlobError(pattern + ": out of memory while matching");
  std::sort(names.begin(), names.end());  // std::string compares bytes
  FileGlobMatch match;
  for (auto& n : names) {
    if (const auto why = unreadable_entry(n, what)) match.skipped.push_back({n, why->reason, why->folder});
    else match.files.emplace_back(std::move(n));
  }
  return match;
}

std::vector<std::filesystem::path> expand_file_glob(const std::string& pattern) {
  return match_file_glob(pattern).files;
}

}  // namespace explica::formats
