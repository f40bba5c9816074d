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

// A cache's lock (issue 24, item 6a): CACHE/lock, flock(2) as well.  A cache may be shared by
// output folders and users, so the output folder's lock does not cover it: `explica gc` of one
// folder could remove an object a run of another folder had just stored and not yet recorded in
// its manifest or history, and that run then lost its fresh output's object.  So every command
// that adds objects to a cache or relies on objects staying in it (run, checkout, push, pull)
// holds the cache's lock shared, from before its first store until its manifest and history
// name what it stored; gc holds it exclusive while it decides and removes.  Runs never refuse
// to wait for a gc (it is short); gc waits for runs only with --wait, else it exits 2 saying so.
class CacheLock {
 public:
  enum class Mode { Shared, Exclusive };
  // Shared: waits (saying so) while a gc holds it.  Exclusive: throws cli::InputError "cache C
  // is in use by a running explica ..." when held and !wait.
  CacheLock(const std::filesystem::path& cache, Mode mode, bool wait, const std::string& what);
  ~CacheLock();
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;

  static std::filesystem::path lock_file(const std::filesystem::path& cache);

 private:
  int fd_ = -1;
  Mode mode_;
};

}  // namespace explica::pipelines::versioning
