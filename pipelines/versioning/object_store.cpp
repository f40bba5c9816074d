// The content-addressed cache's objects (object_store.hpp).
#include "pipelines/versioning/object_store.hpp"

#include <fcntl.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <system_error>
#include <vector>

#include "formats/output_files.hpp"
#include "pipelines/versioning/file_hash.hpp"

namespace explica::pipelines::versioning {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void throw_errno(int error, const std::string& what) {
  throw std::system_error(error, std::generic_category(), what);
}

bool valid_hash(const std::string& hash) {
  if (hash.size() != 32) return false;
  for (const char c : hash)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

}  // namespace

const char* link_kind_name(LinkKind kind) {
  switch (kind) {
    case LinkKind::HardLink: return "hard link";
    case LinkKind::Reflink: return "reflink";
    case LinkKind::Copy: return "copy";
  }
  return "?";
}

LinkKind link_or_copy(const fs::path& from, const fs::path& to, bool allow_hard_link) {
  if (allow_hard_link && ::link(from.c_str(), to.c_str()) == 0) return LinkKind::HardLink;
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) throw_errno(errno, "cannot read " + from.string());
  const int out = ::open(to.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (out < 0) {
    const int error = errno;
    ::close(in);
    throw_errno(error, "cannot create " + to.string());
  }
  auto fail = [&](const std::string& what) {
    const int error = errno;
    ::close(in);
    ::close(out);
    ::unlink(to.c_str());
    throw_errno(error, what + " " + to.string());
  };
  LinkKind kind = LinkKind::Copy;
  if (::ioctl(out, FICLONE, in) == 0) {
    kind = LinkKind::Reflink;
  } else {
    std::vector<char> buffer(1 << 20);
    for (;;) {
      const ssize_t n = ::read(in, buffer.data(), buffer.size());
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("cannot read " + from.string() + " into");
      if (n == 0) break;
      ssize_t done = 0;
      while (done < n) {
        const ssize_t w = ::write(out, buffer.data() + done, static_cast<std::size_t>(n - done));
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
          if (w == 0) errno = ENOSPC;
          fail("cannot write");
        }
        done += w;
      }
    }
  }
  if (::fsync(out) != 0) fail("cannot fsync");
  ::close(in);
  if (::close(out) != 0) {
    const int error = errno;
    ::unlink(to.c_str());
    throw_errno(error, "cannot close " + to.string());
  }
  return kind;
}

fs::path cache_folder(const fs::path& output_dir, const fs::path& option) {
  if (!option.empty()) return option;
  if (const char* env = std::getenv("EXPLICA_CACHE"); env && *env) return env;
  return output_dir / ".cache";
}

ObjectStore::ObjectStore(fs::path root) : root_(std::move(root)) {}

fs::path ObjectStore::object_path(const std::string& hash) const {
  if (!valid_hash(hash)) throw std::invalid_argument("not an object hash: '" + hash + "'");
  return root_ / "objects" / hash.substr(0, 2) / hash.substr(2);
}

bool ObjectStore::contains(const std::string& hash) const {
  std::error_code ignored;
  return valid_hash(hash) && fs::is_regular_file(object_path(hash), ignored);
}

void ObjectStore::put(const fs::path& file, const std::string& hash) {
  if (contains(hash)) return;
  const fs::path target = object_path(hash);
  fs::create_directories(target.parent_path());
  formats::install_file(target, [&](const fs::path& temporary) {
    link_or_copy(file, temporary);
    // Read-only: a link in an output folder is the object itself (see the header).  A hard link
    // shares the mode with the output path, which is then read-only too; writers replace it by rename.
    ::chmod(temporary.c_str(), 0444);
  });
}

bool ObjectStore::verify(const std::string& hash) const {
  try {
    return contains(hash) && file_hash(object_path(hash)) == hash;
  } catch (const std::system_error&) {
    return false;
  }
}

void ObjectStore::remove(const std::string& hash) const {
  std::error_code ignored;
  fs::remove(object_path(hash), ignored);
}

bool ObjectStore::restore(const std::string& hash, const fs::path& target) {
  if (!contains(hash)) return false;
  if (!verify(hash)) {
    remove(hash);
    return false;
  }
  formats::install_file(target, [&](const fs::path& temporary) { link_or_copy(object_path(hash), temporary); });
  return true;
}

std::uintmax_t ObjectStore::copy_from(const ObjectStore& from, const std::string& hash) {
  if (contains(hash)) return 0;
  const fs::path target = object_path(hash);
  fs::create_directories(target.parent_path());
  std::uintmax_t bytes = 0;
  formats::install_file(target, [&](const fs::path& temporary) {
    link_or_copy(from.object_path(hash), temporary, /*allow_hard_link=*/false);
    const std::string arrived = file_hash(temporary, &bytes);
    if (arrived != hash)
      throw std::runtime_error("object " + hash + " from " + from.root().string() + " arrived as " + arrived +
                               ": damaged at the source or in transit; not stored");
    ::chmod(temporary.c_str(), 0444);
  });
  return bytes;
}

std::vector<ObjectStore::Object> ObjectStore::list() const {
  std::vector<Object> out;
  std::error_code ec;
  const fs::path objects = root_ / "objects";
  if (!fs::is_directory(objects, ec)) return out;
  for (const auto& dir : fs::directory_iterator(objects, ec)) {
    if (!dir.is_directory(ec)) continue;
    for (const auto& file : fs::directory_iterator(dir.path(), ec)) {
      const std::string hash = dir.path().filename().string() + file.path().filename().string();
      if (!valid_hash(hash) || !file.is_regular_file(ec)) continue;
      out.push_back(Object{hash, file.file_size(ec)});
    }
  }
  return out;
}

void ObjectStore::sweep_temporaries() const {
  std::error_code ec;
  for (const char* part : {"objects", "runs"}) {
    const fs::path folder = root_ / part;
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& dir : fs::directory_iterator(folder, ec))
      if (dir.is_directory(ec)) formats::remove_stale_temporaries_in(dir.path());
  }
}

}  // namespace explica::pipelines::versioning
