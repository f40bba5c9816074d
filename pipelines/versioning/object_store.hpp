#pragma once
// The content-addressed cache: every output a run made, stored once under the hash of its bytes
// (CACHE/objects/XX/HASH-REST), as Nix's and Bazel's stores and DVC's cache do.  The output
// folder holds links to these objects: a hard link where the cache is on the same file system,
// else a reflink (FICLONE) where the file system can share blocks, else a copy.
//
// Objects are immutable.  They are made read-only, and every writer of explica replaces a file
// by renaming a new one over it (record files, labels, manifests: formats/output_files.hpp), so
// a later run that rewrites an output gives the path a new inode and never touches the object
// its old inode was.  Something that writes into an output in place (dd conv=notrunc as root)
// does change a hard-linked object too, which is why every restore reads the object through
// and checks its hash first: a damaged object is removed and its step reruns.
//
// Where the cache is: --cache DIR, else the EXPLICA_CACHE environment variable, else
// OUT/.cache of the output folder (cache_folder()).  One cache may be shared by pipelines and
// users; all its writes are temporary name + rename, so concurrent writers of one object agree.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace explica::pipelines::versioning {

enum class LinkKind { HardLink, Reflink, Copy };
const char* link_kind_name(LinkKind kind);

// Makes `to` (which must not exist) hold `from`'s bytes: hard link, else reflink, else copy
// (written, fsynced and closed with checks).  `allow_hard_link` false skips the first (a remote
// keeps its own inodes).  Throws std::system_error.
LinkKind link_or_copy(const std::filesystem::path& from, const std::filesystem::path& to, bool allow_hard_link = true);

// The cache folder a run of output folder `output_dir` uses (see above).
std::filesystem::path cache_folder(const std::filesystem::path& output_dir, const std::filesystem::path& option);

class ObjectStore {
 public:
  explicit ObjectStore(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  std::filesystem::path object_path(const std::string& hash) const;
  bool contains(const std::string& hash) const;

  // Stores `file`, whose bytes hash to `hash`, unless the object is there already.
  void put(const std::filesystem::path& file, const std::string& hash);
  // Makes `target` hold object `hash`: reads the object through and checks its hash, then links it
  // beside target under a temporary name and renames it into place.  false when the object is
  // missing or damaged (a damaged one is removed).
  bool restore(const std::string& hash, const std::filesystem::path& target);
  // Copies object `hash` of `from` into this store unless present: temporary name, hash checked
  // on arrival, rename.  Returns the bytes copied (0 when it was there); throws when the copy
  // does not hash to `hash` (the temporary is removed).
  std::uintmax_t copy_from(const ObjectStore& from, const std::string& hash);
  // Whether the object's bytes hash to its name.
  bool verify(const std::string& hash) const;
  void remove(const std::string& hash) const;

  struct Object {
    std::string hash;
    std::uintmax_t bytes = 0;
  };
  std::vector<Object> list() const;
  // Removes the temporaries that interrupted stores left (their writer no longer runs).
  void sweep_temporaries() const;

 private:
  std::filesystem::path root_;
};

}  // namespace explica::pipelines::versioning
