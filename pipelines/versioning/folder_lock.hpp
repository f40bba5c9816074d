#pragma once
// One run per output folder at a time.  `explica run` (and checkout, gc) hold an exclusive
// flock(2) on OUT/.explica/lock for as long as they change the folder, with their PID written
// in the file.  A second one exits 2 naming that PID, or with `wait` blocks until the first
// ends.  The kernel drops the lock when its holder dies however it dies (SIGKILL included), so
// a lock left by a killed process never blocks: the file may stay, the lock does not.
#include <filesystem>
#include <string>

namespace explica::pipelines::versioning {

class FolderLock {
 public:
  // Throws cli::InputError "output folder OUT is in use by PID N (explica run ...); ..." when held
  // and !wait.  `what` names the command for the message the other side gets.
  FolderLock(const std::filesystem::path& folder, bool wait, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  static std::filesystem::path lock_file(const std::filesystem::path& folder);

 private:
  int fd_ = -1;
};

}  // namespace explica::pipelines::versioning
