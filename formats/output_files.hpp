#pragma once
// The one way explica writes a file (record files, label files, manifests, plans, reports, caches,
// keys, the runner's bookkeeping): every writer goes through OutputFile, replace_file or
// install_file here, none opens an output itself.
//
// Where the bytes go depends on what the target is (resolve_output_target):
//   missing or a regular file   a fresh temporary beside it, fsynced, renamed over it, then the
//                               folder fsynced: the target gets a new inode and never changes in
//                               place (an output restored from the cache is a hard link to the
//                               cache's read-only object, pipelines/versioning/object_store.hpp;
//                               writing it in place would change the object too, even a
//                               read-only one when the writer is root);
//   a symbolic link             written through: the file at the end of the link (chain) is
//                               replaced as above, the link stays a link (a dangling link creates
//                               the file it names, as a shell's `>` does);
//   a character device or FIFO  written in place, never renamed over: `-o /dev/null` discards,
//                               `-o /dev/stdout` and a named pipe stream (a FIFO's open waits for
//                               its reader, as a shell's `>` does).  Renaming over /dev/null as
//                               root used to leave a regular file there, which broke every later
//                               program of the machine that wrote to it;
//   a folder, a block device    refused with the reason: OutputFileError "TARGET: is a folder".
//   or a socket
//
// Temporaries are named TARGET.tmp-PID-N (N counts the temporaries one process made; TARGET.tmp-PID
// is the form older writers used, still swept).  A process killed mid-write leaves one behind;
// the next write of the same TARGET removes those whose PID no longer runs (only names of exactly
// that pattern, only for that TARGET, never a live writer's).  Outputs are never written into a
// folder that does not exist: a mistyped `-o /nonexistent/dir/x.rec` is an error, not a new
// folder tree; the pipeline runner makes the folders it owns itself.
#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace explica::formats {

class OutputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What is wrong with the folder `target` would be written into: "folder DIR does not exist",
// "DIR is not a folder", "cannot use folder DIR: REASON"; empty when it is an existing folder
// (or target is a bare name: the working directory).  *missing is set when it does not exist.
std::string output_folder_problem(const std::filesystem::path& target, bool* missing = nullptr);

// Throws OutputFileError "FILE: " + output_folder_problem(FILE) when there is one.
void check_output_folder(const std::filesystem::path& target);

// Where a write of `target` lands.  `file` is the file to replace (the target, or the end of its
// symbolic-link chain); `in_place` is set for a character device or FIFO (then `file` is the
// target as given, which open(2) follows).  Throws OutputFileError for a folder, a block device, a
// socket, a link loop or a missing folder.
struct OutputTarget {
  std::filesystem::path file;
  bool in_place = false;
};
OutputTarget resolve_output_target(const std::filesystem::path& target);

// One output being written.  Bytes go to the temporary (or, in place, to the device); commit()
// makes them the target's content.  Destroyed or abandon()ed before commit(), it removes its
// temporary and the target stays as it was.  Every failure throws OutputFileError naming the target.
class OutputFile {
 public:
  explicit OutputFile(const std::filesystem::path& target, mode_t mode = 0644);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view bytes);
  void commit();   // fsync, rename into place, fsync the folder (in place: fsync where it applies)
  void abandon();  // no-op once committed

  const std::filesystem::path& target() const { return target_; }
  bool in_place() const { return in_place_; }

 private:
  [[noreturn]] void fail(const std::string& what, int error);

  std::filesystem::path target_;     // as the caller named it
  std::filesystem::path file_;       // what is replaced (resolved)
  std::filesystem::path temporary_;  // empty in place
  int fd_ = -1;
  bool in_place_ = false;
  bool done_ = false;
};

// Writes `bytes` as the new content of `target` (OutputFile, committed).
void replace_file(const std::filesystem::path& target, std::string_view bytes, mode_t mode = 0644);

// For writers whose content already is a file (a hard link to or copy of a cached object):
// `fill` creates the given temporary path, which is then renamed over the resolved target and
// the folder fsynced; if `fill` throws, the temporary is removed.  A character device or FIFO
// target is refused (a cached object is never poured into a device).
void install_file(const std::filesystem::path& target, const std::function<void(const std::filesystem::path&)>& fill);

// fsyncs a folder after a rename into it (errors ignored: some filesystems refuse it, and the
// rename itself has happened).
void fsync_folder(const std::filesystem::path& folder);

// A fresh TARGET.tmp-PID-N beside the target (as named: callers pass a resolved file).
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

// Whether `name` is a temporary name (NAME.tmp-PID or NAME.tmp-PID-N, NAME non-empty) of any
// target; the PID it holds goes to *pid.
bool is_temporary_name(const std::string& name, long* pid = nullptr);

// Whether `name` is one of TARGET's temporary names; the PID it holds goes to *pid.
bool is_temporary_name_of(const std::string& target_filename, const std::string& name, long* pid = nullptr);

// Removes TARGET's temporaries left by processes that no longer run; returns how many.
// Errors (a folder it cannot list, a file it cannot remove) are ignored: they only leave litter.
std::size_t remove_stale_temporaries(const std::filesystem::path& target);

// The same for every target's temporaries directly in `folder` (the pipeline runner's sweep of
// its output folder at start); returns the paths removed.
std::vector<std::filesystem::path> remove_stale_temporaries_in(const std::filesystem::path& folder);

}  // namespace explica::formats
