#pragma once
// How every output file of formats/ is opened: beside its target, under a temporary name that
// says which process wrote it, then renamed into place (record files, label files, manifests).
//
//   TARGET.tmp-PID-N    N counts the temporaries one process made
//   TARGET.tmp-PID      the form older writers (and manifests before them) used; still swept
//
// A process killed mid-write leaves such a file behind; the next write of the same TARGET
// removes the ones whose PID no longer runs (only names of exactly that pattern, only for that
// TARGET, never a live writer's).  Outputs are never written into a folder that does not exist:
// a mistyped `-o /nonexistent/dir/x.rec` is an error, not a new folder tree; the pipeline
// runner makes the folders it owns itself.
#include <filesystem>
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

// A fresh TARGET.tmp-PID-N beside the target.
std::filesystem::path temporary_path_for(const std::filesystem::path& target);

// Writes `bytes` as the new content of `target`: into a fresh temporary beside it (fsynced),
// then renamed over it, so `target` gets a new inode and never changes in place.  An output
// restored from the cache is a hard link to the cache's object (pipelines/versioning/
// object_store.hpp): writing it in place, as std::ofstream does, would change the object too,
// even a read-only one when the writer is root.  Throws OutputFileError naming the file.
void replace_file(const std::filesystem::path& target, std::string_view bytes);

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
