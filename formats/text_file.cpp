// POSIX open/fstat/read rather than std::ifstream, so that a failure says why (errno) and a
// folder is named as one instead of reading as an empty file.
#include "formats/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace explica::formats {

namespace {

[[noreturn]] void fail_errno(const std::string& path, int error) {
  throw TextFileError(path + ": cannot read: " + std::strerror(error));
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::string read_text_file(const std::string& path, const char* what, std::size_t max_bytes) {
  if (path.empty()) throw TextFileError("(empty path): cannot read: no file name given");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail_errno(path, errno);
  if (S_ISDIR(st.st_mode)) throw TextFileError(path + ": is a folder, expected a " + what);
  const auto too_large = [&] {
    throw TextFileError(path + ": larger than " + std::to_string(max_bytes >> 20) + " MB; explica reads a " + what +
                    " of at most " + std::to_string(max_bytes >> 20) + " MB");
  };
  if (S_ISREG(st.st_mode) && static_cast<std::uintmax_t>(st.st_size) > max_bytes) too_large();
  Descriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) fail_errno(path, errno);
  std::string text;
  if (S_ISREG(st.st_mode)) text.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_errno(path, errno);
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) too_large();
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace explica::formats
