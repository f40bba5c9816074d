// Streams a file through XXH3-128 in 1 MiB reads (file_hash.hpp).
#include "pipelines/versioning/file_hash.hpp"

#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <vector>

#include "formats/content_hash.hpp"
#include "formats/text_file.hpp"

namespace explica::pipelines::versioning {

std::string file_hash(const std::filesystem::path& path, std::uintmax_t* bytes) {
  std::error_code error;
  if (!std::filesystem::exists(path, error) && !error) return {};
  // The one reader (formats/text_file.hpp): a FIFO or a device is refused, not hashed forever.
  formats::InputFile file(path.string(), "file");
  const int fd = file.descriptor();
  formats::ContentHasher hasher;
  std::vector<char> buffer(1 << 20);
  std::uintmax_t total = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::system_error(errno, std::generic_category(), "cannot read " + path.string());
    if (n == 0) break;
    hasher.update(buffer.data(), static_cast<std::size_t>(n));
    total += static_cast<std::uintmax_t>(n);
  }
  if (bytes) *bytes = total;
  return hasher.hex_digest();
}

}  // namespace explica::pipelines::versioning
