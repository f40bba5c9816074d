#include "formats/output_files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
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

std::string output_folder_problem(const std::filesystem::path& target, bool* missing) {
  if (missing) *missing = false;
  const std::filesystem::path parent = target.parent_path();
  if (parent.empty()) return {};  // the current folder
  std::error_code error;
  const auto status = std::filesystem::status(parent, error);
  if (status.type() == std::filesystem::file_type::not_found) {
    if (missing) *missing = true;
    return "folder " + parent.string() + " does not exist";
  }
  if (error) return "cannot use folder " + parent.string() + ": " + error.message();
  if (status.type() != std::filesystem::file_type::directory) return parent.string() + " is not a folder";
  return {};
}

void check_output_folder(const std::filesystem::path& target) {
  const std::string problem = output_folder_problem(target);
  if (!problem.empty()) throw OutputFileError(target.string() + ": " + problem);
}

std::filesystem::path temporary_path_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  auto name = target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
              std::to_string(counter.fetch_add(1));
  return target.parent_path() / name;
}

void replace_file(const std::filesystem::path& target, std::string_view bytes) {
  const std::filesystem::path temporary = temporary_path_for(target);
  const auto fail = [&](const std::string& what, int error) {
    ::unlink(temporary.c_str());
    throw OutputFileError(target.string() + ": cannot " + what + ": " + std::strerror(error));
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputFileError(target.string() + ": cannot write: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n == 0 ? ENOSPC : errno;
      ::close(fd);
      fail("write", error);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail("fsync", error);
  }
  if (::close(fd) != 0) fail("close", errno);
  if (::rename(temporary.c_str(), target.c_str()) != 0) fail("rename into place", errno);
}

namespace {

// The PID of `name` when, from `begin` (just after ".tmp-"), it reads PID or PID-N.
bool parse_temporary_tail(const std::string& name, std::size_t begin, long* pid) {
  std::size_t dash = name.find('-', begin);
  if (dash == std::string::npos) dash = name.size();
  else if (!all_digits(name, dash + 1, name.size())) return false;
  if (!all_digits(name, begin, dash)) return false;
  if (pid) *pid = std::stol(name.substr(begin, dash - begin));
  return true;
}

// No process of that PID runs (kill(pid, 0) fails with ESRCH only then; EPERM means it runs as
// another user, and a recycled PID merely keeps a stale file until that process ends).  Our own
// PID is never stale: a writer of this process may be at work.
bool writer_gone(long pid) {
  if (pid == ::getpid()) return false;
  return pid > 0 && pid <= INT32_MAX && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Removes the entries of `folder` that `is_stale_name` accepts and whose writer is gone.
template <class Accept>
std::vector<std::filesystem::path> sweep(const std::filesystem::path& folder, Accept is_stale_name) {
  std::vector<std::filesystem::path> removed;
  std::error_code error;
  for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    long pid = 0;
    std::error_code type_error;
    if (!it->is_regular_file(type_error) || it->is_symlink(type_error)) continue;
    if (!is_stale_name(it->path().filename().string(), &pid) || !writer_gone(pid)) continue;
    std::error_code remove_error;
    if (std::filesystem::remove(it->path(), remove_error)) removed.push_back(it->path());
  }
  return removed;
}

}  // namespace

bool is_temporary_name(const std::string& name, long* pid) {
  const auto mark = name.rfind(".tmp-");
  return mark != std::string::npos && mark > 0 && parse_temporary_tail(name, mark + 5, pid);
}

bool is_temporary_name_of(const std::string& target_filename, const std::string& name, long* pid) {
  const std::string prefix = target_filename + ".tmp-";
  return name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
         parse_temporary_tail(name, prefix.size(), pid);
}

std::size_t remove_stale_temporaries(const std::filesystem::path& target) {
  const std::string filename = target.filename().string();
  return sweep(target.parent_path().empty() ? "." : target.parent_path(),
               [&](const std::string& name, long* pid) { return is_temporary_name_of(filename, name, pid); })
      .size();
}

std::vector<std::filesystem::path> remove_stale_temporaries_in(const std::filesystem::path& folder) {
  return sweep(folder, [](const std::string& name, long* pid) { return is_temporary_name(name, pid); });
}

}  // namespace explica::formats
