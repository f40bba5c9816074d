#include "formats/output_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <system_error>

namespace explica::formats {
namespace {

bool all_digits(const std::string& text, std::size_t begin, std::size_t end) {
  if (begin >= end || end - begin > 18) return false;
  for (std::size_t i = begin; i < end; ++i)
    if (text[i] < '0' || text[i] > '9') return false;
  return true;
}

}  // namespace

void check_output_folder(const std::filesystem::path& target) {
  const std::filesystem::path parent = target.parent_path();
  if (parent.empty()) return;  // the current folder
  std::error_code error;
  const auto status = std::filesystem::status(parent, error);
  if (status.type() == std::filesystem::file_type::not_found)
    throw OutputFileError(target.string() + ": folder " + parent.string() + " does not exist");
  if (error) throw OutputFileError(target.string() + ": cannot use folder " + parent.string() + ": " + error.message());
  if (status.type() != std::filesystem::file_type::directory)
    throw OutputFileError(target.string() + ": " + parent.string() + " is not a folder");
}

std::filesystem::path temporary_path_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  auto name = target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
              std::to_string(counter.fetch_add(1));
  return target.parent_path() / name;
}

bool is_temporary_name_of(const std::string& target_filename, const std::string& name, long* pid) {
  const std::string prefix = target_filename + ".tmp-";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return false;
  const std::size_t dash = name.find('-', prefix.size());
  if (dash == std::string::npos || !all_digits(name, prefix.size(), dash) || !all_digits(name, dash + 1, name.size()))
    return false;
  if (pid) *pid = std::stol(name.substr(prefix.size(), dash - prefix.size()));
  return true;
}

std::size_t remove_stale_temporaries(const std::filesystem::path& target) {
  const std::filesystem::path parent = target.parent_path().empty() ? "." : target.parent_path();
  const std::string filename = target.filename().string();
  std::size_t removed = 0;
  std::error_code error;
  for (std::filesystem::directory_iterator it(parent, error), end; !error && it != end; it.increment(error)) {
    long pid = 0;
    if (!is_temporary_name_of(filename, it->path().filename().string(), &pid)) continue;
    if (pid == ::getpid()) continue;  // ours: a writer of this process still at work
    // kill(pid, 0) fails with ESRCH only when no such process exists; EPERM means it runs (as
    // another user), and a recycled PID merely keeps a stale file until that process ends.
    if (pid > 0 && pid <= INT32_MAX && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code remove_error;
      if (std::filesystem::remove(it->path(), remove_error)) ++removed;
    }
  }
  return removed;
}

}  // namespace explica::formats
