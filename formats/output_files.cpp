#include "formats/output_files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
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

namespace {

constexpr int kMaxLinkHops = 40;  // as the kernel's own limit for a path (ELOOP)

std::string quoted_error(const std::filesystem::path& target, const std::string& what, int error) {
  return target.string() + ": " + what + ": " + std::strerror(error);
}

// "is a folder", "is a block device", "is a socket" for what explica will not write.
const char* refused_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "is a folder";
  if (S_ISBLK(mode)) return "is a block device";
  if (S_ISSOCK(mode)) return "is a socket";
  return "is not a regular file, character device or FIFO";
}

// The end of a symbolic-link chain from `target` whose last element does not exist (a dangling
// link, or no file at all): the name a write creates.
std::filesystem::path end_of_dangling_chain(const std::filesystem::path& target) {
  std::filesystem::path at = target;
  for (int hop = 0; hop <= kMaxLinkHops; ++hop) {
    struct stat link_status {};
    if (::lstat(at.c_str(), &link_status) != 0) {
      if (errno == ENOENT) return at;
      throw OutputFileError(quoted_error(target, "cannot use", errno));
    }
    if (!S_ISLNK(link_status.st_mode)) return at;  // exists after all (a race): the caller's stat decides
    std::error_code error;
    const std::filesystem::path next = std::filesystem::read_symlink(at, error);
    if (error) throw OutputFileError(quoted_error(target, "cannot read the link", error.value()));
    at = next.is_absolute() ? next : at.parent_path() / next;
  }
  throw OutputFileError(quoted_error(target, "cannot use", ELOOP));
}

}  // namespace

OutputTarget resolve_output_target(const std::filesystem::path& target) {
  struct stat status {};
  if (::stat(target.c_str(), &status) == 0) {
    if (S_ISCHR(status.st_mode) || S_ISFIFO(status.st_mode)) return {target, true};
    if (!S_ISREG(status.st_mode))
      throw OutputFileError(target.string() + ": " + refused_kind(status.st_mode) +
                            " (explica writes regular files, character devices and FIFOs)");
    struct stat link_status {};
    if (::lstat(target.c_str(), &link_status) == 0 && !S_ISLNK(link_status.st_mode)) return {target, false};
    // A link to a regular file: the file is replaced, the link kept.
    char* real = ::realpath(target.c_str(), nullptr);
    if (!real) throw OutputFileError(quoted_error(target, "cannot resolve the link", errno));
    std::filesystem::path file(real);
    std::free(real);
    return {file, false};
  }
  if (errno != ENOENT) throw OutputFileError(quoted_error(target, "cannot use", errno));
  const std::filesystem::path file = end_of_dangling_chain(target);
  bool missing = false;
  const std::string problem = output_folder_problem(file, &missing);
  if (!problem.empty())
    throw OutputFileError(target.string() + (file == target ? "" : " (a link to " + file.string() + ")") + ": " + problem);
  return {file, false};
}

OutputFile::OutputFile(const std::filesystem::path& target, mode_t mode) : target_(target) {
  const OutputTarget where = resolve_output_target(target);
  file_ = where.file;
  in_place_ = where.in_place;
  if (in_place_) {
    fd_ = ::open(target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd_ < 0) throw OutputFileError(quoted_error(target, "cannot write", errno));
    struct stat status {};
    // Between the stat and the open the name may have become a regular file: never write one in place.
    if (::fstat(fd_, &status) != 0 || S_ISREG(status.st_mode)) {
      ::close(fd_);
      fd_ = -1;
      throw OutputFileError(target.string() + ": changed while being opened; try again");
    }
    return;
  }
  remove_stale_temporaries(file_);
  temporary_ = temporary_path_for(file_);
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd_ < 0) throw OutputFileError(quoted_error(target, "cannot write", errno));
}

OutputFile::~OutputFile() { abandon(); }

void OutputFile::fail(const std::string& what, int error) {
  abandon();
  throw OutputFileError(quoted_error(target_, what, error));
}

void OutputFile::write(std::string_view bytes) {
  if (done_) throw std::logic_error("OutputFile::write after commit or abandon");
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write", n == 0 ? ENOSPC : errno);
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void OutputFile::commit() {
  if (done_) throw std::logic_error("OutputFile committed twice");
  // A device or FIFO has nothing to sync (EINVAL, EROFS); a file's fsync must succeed.
  if (::fsync(fd_) != 0 && !(in_place_ && (errno == EINVAL || errno == EROFS || errno == ENOTSUP)))
    fail("cannot fsync", errno);
  const int closed = ::close(fd_);
  fd_ = -1;
  if (closed != 0) fail("cannot close", errno);
  if (!in_place_) {
    if (::rename(temporary_.c_str(), file_.c_str()) != 0) fail("cannot rename into place", errno);
    fsync_folder(file_.parent_path());
  }
  done_ = true;
}

void OutputFile::abandon() {
  if (done_) return;
  done_ = true;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
}

void replace_file(const std::filesystem::path& target, std::string_view bytes, mode_t mode) {
  OutputFile out(target, mode);
  out.write(bytes);
  out.commit();
}

void install_file(const std::filesystem::path& target, const std::function<void(const std::filesystem::path&)>& fill) {
  const OutputTarget where = resolve_output_target(target);
  if (where.in_place)
    throw OutputFileError(target.string() + ": is a character device or FIFO; a cached output is installed only as a file");
  remove_stale_temporaries(where.file);
  const std::filesystem::path temporary = temporary_path_for(where.file);
  try {
    fill(temporary);
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
  if (::rename(temporary.c_str(), where.file.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw OutputFileError(quoted_error(target, "cannot rename into place", error));
  }
  fsync_folder(where.file.parent_path());
}

void fsync_folder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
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
