// The output folder's lock (folder_lock.hpp).
#include "pipelines/versioning/folder_lock.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

#include "pipelines/errors/errors.hpp"

namespace explica::pipelines::versioning {
namespace {

std::string holder_of(int fd) {
  char buffer[256] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string text = n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  return text.empty() ? "another process" : text;
}

}  // namespace

std::filesystem::path FolderLock::lock_file(const std::filesystem::path& folder) { return folder / ".explica" / "lock"; }

FolderLock::FolderLock(const std::filesystem::path& folder, bool wait, const std::string& what) {
  const auto file = lock_file(folder);
  std::filesystem::create_directories(file.parent_path());
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "cannot open " + file.string());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) {
      const int error = errno;
      ::close(fd_);
      throw std::system_error(error, std::generic_category(), "cannot lock " + file.string());
    }
    const std::string holder = holder_of(fd_);
    if (!wait) {
      ::close(fd_);
      fd_ = -1;
      throw cli::InputError("output folder " + folder.string() + " is in use by " + holder + " (lock " +
                            file.string() + "); run again when it ends, or add --wait to wait for it");
    }
    fmt::print(stderr, "waiting for {} to finish with {}\n", holder, folder.string());
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        const int error = errno;
        ::close(fd_);
        throw std::system_error(error, std::generic_category(), "cannot lock " + file.string());
      }
    }
  }
  const std::string me = fmt::format("PID {} ({})\n", ::getpid(), what);
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, me.data(), me.size(), 0);
  }
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  [[maybe_unused]] const int ignored = ::ftruncate(fd_, 0);
  ::close(fd_);  // releases the flock
}

std::filesystem::path CacheLock::lock_file(const std::filesystem::path& cache) { return cache / "lock"; }

CacheLock::CacheLock(const std::filesystem::path& cache, Mode mode, bool wait, const std::string& what)
    : mode_(mode) {
  const auto file = lock_file(cache);
  std::filesystem::create_directories(cache);
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "cannot open " + file.string());
  const int operation = mode == Mode::Shared ? LOCK_SH : LOCK_EX;
  if (::flock(fd_, operation | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK) {
      const int error = errno;
      ::close(fd_);
      throw std::system_error(error, std::generic_category(), "cannot lock " + file.string());
    }
    // Held exclusive, the file names the gc; held shared, it is empty (several runs may hold it).
    const std::string text = holder_of(fd_);
    const std::string holder = text == "another process" ? "a running explica run, checkout, push or pull" : text;
    if (mode == Mode::Exclusive && !wait) {
      ::close(fd_);
      fd_ = -1;
      throw cli::InputError("cache " + cache.string() + " is in use by " + holder + " (lock " + file.string() +
                            "); run again when it ends, or add --wait to wait for it");
    }
    fmt::print(stderr, "waiting for {} to finish with the cache {}\n", holder, cache.string());
    while (::flock(fd_, operation) != 0) {
      if (errno != EINTR) {
        const int error = errno;
        ::close(fd_);
        throw std::system_error(error, std::generic_category(), "cannot lock " + file.string());
      }
    }
  }
  if (mode == Mode::Exclusive) {
    const std::string me = fmt::format("PID {} ({})\n", ::getpid(), what);
    if (::ftruncate(fd_, 0) == 0) {
      [[maybe_unused]] const ssize_t n = ::pwrite(fd_, me.data(), me.size(), 0);
    }
  }
}

CacheLock::~CacheLock() {
  if (fd_ < 0) return;
  if (mode_ == Mode::Exclusive) {
    [[maybe_unused]] const int ignored = ::ftruncate(fd_, 0);
  }
  ::close(fd_);  // releases the flock
}

}  // namespace explica::pipelines::versioning
