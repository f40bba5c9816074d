// Transfers between a cache and a remote folder (remote.hpp).
#include "pipelines/versioning/remote.hpp"

#include "pipelines/errors/errors.hpp"

namespace explica::pipelines::versioning {

void transfer_run(const ObjectStore& from_store, const RunCache& from_runs, ObjectStore& to_store,
                  const RunCache& to_runs, const std::string& key, Transfer& count) {
  const auto entry = from_runs.load(key);
  if (!entry) throw std::runtime_error("run-cache entry " + key + " is missing in " + from_store.root().string());
  if (to_store.contains(entry->file_hash)) {
    ++count.objects_present;
  } else {
    if (!from_store.contains(entry->file_hash))
      throw std::runtime_error("object " + entry->file_hash + " (step " + entry->step + ") is missing in " +
                               from_store.root().string() + " (removed by gc?)");
    count.bytes_copied += to_store.copy_from(from_store, entry->file_hash);
    ++count.objects_copied;
  }
  if (to_runs.copy_from(from_runs, key))
    ++count.entries_copied;
  else
    ++count.entries_present;
}

void check_remote_folder(const std::filesystem::path& remote) {
  std::error_code ec;
  if (!std::filesystem::is_directory(remote, ec))
    throw cli::InputError("--remote " + remote.string() + ": folder does not exist (make it first: a remote is shared "
                          "storage, never created by a typo)");
}

}  // namespace explica::pipelines::versioning
