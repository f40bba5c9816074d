// Glob patterns over the file system through glob(3) (see file_glob.hpp).
#include "formats/file_glob.hpp"

#include <glob.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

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

std::vector<std::filesystem::path> expand_file_glob(const std::string& pattern) {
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
  std::vector<std::filesystem::path> files;
  for (auto& n : names) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(n, ec)) files.emplace_back(std::move(n));
  }
  return files;
}

}  // namespace explica::formats
