// Opening a user's file for reading (see text_file.hpp): POSIX open/fstat/read rather than
// std::ifstream, so that a failure says why (errno), a FIFO never blocks and a folder is named
// as one instead of reading as an empty file.
#include "formats/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <streambuf>

namespace explica::formats {

namespace {

[[noreturn]] void fail_errno(const std::string& path, int error) {
  throw TextFileError(path, std::string("cannot read: ") + std::strerror(error));
}

}  // namespace

// A read buffer over the descriptor: what std::istream needs of it (underflow), no seeking.
class InputFile::Buffer : public std::streambuf {
 public:
  Buffer(int fd, const std::string& path) : fd_(fd), path_(path) {}

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    for (;;) {
      const ssize_t n = ::read(fd_, data_, sizeof data_);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail_errno(path_, errno);  // the stream's exceptions() decide; readers check bad()
      if (n == 0) return traits_type::eof();
      setg(data_, data_, data_ + n);
      return traits_type::to_int_type(*gptr());
    }
  }

 private:
  int fd_;
  const std::string& path_;
  char data_[1 << 16];
};

std::string non_regular_kind(unsigned mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

InputFile::InputFile(const std::string& path, const char* what) : path_(path), what_(what) {
  if (path.empty()) throw TextFileError("(empty path)", std::string("cannot read: no ") + what + " name given");
  // O_NONBLOCK: opening a FIFO that has no writer returns at once instead of waiting for one;
  // O_NOCTTY: a terminal never becomes the controlling one.  Both only matter for what is
  // refused below.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd_ < 0) {
    // A socket cannot be opened (ENXIO): name it as what it is.
    struct stat st {};
    if (errno == ENXIO && ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode))
      throw TextFileError(path, std::string("is a socket, not a regular file (expected a ") + what + ")");
    fail_errno(path, errno);
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    fail_errno(path, error);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    if (S_ISDIR(st.st_mode)) throw TextFileError(path, std::string("is a folder, expected a ") + what);
    throw TextFileError(path, "is " + non_regular_kind(st.st_mode) + ", not a regular file (expected a " + what + ")");
  }
  size_ = static_cast<std::uintmax_t>(st.st_size);
  // A regular file never blocks; reads go back to the plain blocking form.
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
}

InputFile::~InputFile() {
  stream_.reset();
  buffer_.reset();
  if (fd_ >= 0) ::close(fd_);
}

std::string InputFile::read_all(std::size_t max_bytes) {
  const std::string bound = max_bytes % (std::size_t{1} << 20) == 0 ? std::to_string(max_bytes >> 20) + " MB"
                                                                     : std::to_string(max_bytes) + " bytes";
  const auto too_large = [&] {
    throw TextFileError(path_, "larger than " + bound + "; explica reads a " + what_ + " of at most " + bound);
  };
  if (size_ > max_bytes) too_large();
  std::string text;
  text.reserve(static_cast<std::size_t>(size_));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_errno(path_, errno);
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) too_large();  // grew while read
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

std::istream& InputFile::stream() {
  if (!stream_) {
    buffer_ = std::make_unique<Buffer>(fd_, path_);
    stream_ = std::make_unique<std::istream>(buffer_.get());
  }
  return *stream_;
}

std::FILE* InputFile::release_to_stdio() {
  std::FILE* file = ::fdopen(fd_, "rb");
  if (!file) fail_errno(path_, errno);
  fd_ = -1;
  return file;
}

std::optional<Unreadable> unreadable_entry(const std::string& path, const char* what) {
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0) return Unreadable{std::string("cannot read: ") + std::strerror(errno)};
  if (S_ISLNK(link.st_mode)) {
    struct stat target {};
    if (::stat(path.c_str(), &target) != 0) {
      const int error = errno;
      char buffer[4096];
      const ssize_t n = ::readlink(path.c_str(), buffer, sizeof buffer);
      const std::string to = n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
      const std::filesystem::path entry(path);
      const std::filesystem::path resolved = (entry.parent_path() / to).lexically_normal();
      if (!to.empty() && (resolved == entry.lexically_normal() || std::filesystem::path(to) == entry.lexically_normal()))
        return Unreadable{"a symbolic link to itself"};
      if (error == ELOOP) return Unreadable{"a symbolic link loop (" + std::string(std::strerror(error)) + ")"};
      if (error == ENOENT) return Unreadable{"a symbolic link to " + to + ", which does not exist"};
      return Unreadable{"a symbolic link that cannot be followed: " + std::string(std::strerror(error))};
    }
  }
  try {
    InputFile file(path, what);
  } catch (const TextFileError& e) {
    struct stat st {};
    return Unreadable{e.reason(), ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)};
  }
  return std::nullopt;
}

std::string read_text_file(const std::string& path, const char* what, std::size_t max_bytes) {
  InputFile file(path, what);
  return file.read_all(max_bytes);
}

}  // namespace explica::formats
