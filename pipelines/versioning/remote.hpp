#pragma once
// A shared remote (DVC's push/pull) is a folder, on NFS or a mounted bucket, laid out as a cache
// (objects/, runs/).  Transfers copy only what the other side lacks, object before run-cache
// entry (so an entry never names an object the other side does not have), each object written
// under a temporary name, its hash checked on arrival, then renamed: a remote or cache never
// holds a half-written object under its final name, whatever interrupts the copy.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipelines/versioning/object_store.hpp"
#include "pipelines/versioning/run_cache.hpp"

namespace explica::pipelines::versioning {

struct Transfer {
  std::size_t objects_copied = 0;
  std::size_t objects_present = 0;
  std::uintmax_t bytes_copied = 0;
  std::size_t entries_copied = 0;
  std::size_t entries_present = 0;
};

// Copies run-cache entry `key` and the object it names from (from_store, from_runs) to
// (to_store, to_runs), each unless present there.  Throws when the source lacks them or an
// object arrives damaged.
void transfer_run(const ObjectStore& from_store, const RunCache& from_runs, ObjectStore& to_store,
                  const RunCache& to_runs, const std::string& key, Transfer& count);

// A remote folder must exist (it is shared storage, not something to create by a typo);
// throws cli::InputError otherwise.
void check_remote_folder(const std::filesystem::path& remote);

}  // namespace explica::pipelines::versioning
