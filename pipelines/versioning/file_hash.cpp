// Streams a file through XXH3-128 in 1 MiB reads (file_hash.hpp).
#include "pipelines/versioning/file_hash.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <vector>

#include "formats/content_hash.hpp"

namespace explica::pipelines::versioning {

std::string file_hash(const std::filesystem::path& path, std::uintmax_t* bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return {};
    throw std::system_error(errno, std::generic_category(), "cannot read " + path.string());
  }
  formats::ContentHasher hasher;
  std::vector<char> buffer(1 << 20);
  std::uintmax_t total = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw std::system_error(error, std::generic_category(), "cannot read " + path.string());
    }
    if (n == 0) break;
    hasher.update(buffer.data(), static_cast<std::size_t>(n));
    total += static_cast<std::uintmax_t>(n);
  }
  ::close(fd);
  if (bytes) *bytes = total;
  return hasher.hex_digest();
}

}  // namespace explica::pipelines::versioning
