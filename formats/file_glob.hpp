#pragma once
// The files a glob pattern names, for the stages that read a set of a user's files (the
// import_problems and import_plans steps, `problems = "gripper/prob*.pddl"`), and for the runner
// that hashes that same set into the step's run id.  One expansion for both, so the files a run
// id covers are the files the stage reads.
//
// glob(3) from the C library does the matching: `*`, `?` and `[...]` in any component of the
// path, no `~` or brace expansion, no `**`.  Only regular files are kept, sorted by the bytes of
// their paths (not by locale), so the set and its order depend on nothing but the folder's
// contents; every other match (a folder, a FIFO, a symbolic link loop, a file that cannot be
// opened) is returned as skipped with the reason (formats/text_file.hpp's unreadable_entry),
// for the caller to report and, but for folders, to refuse.  A pattern without wildcards names
// itself when that file exists.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace explica::formats {

class FileGlobError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SkippedEntry {
  std::filesystem::path path;
  std::string reason;   // "a FIFO (named pipe), not a regular file (expected a plan file)", ...
  bool folder = false;  // a folder: reported, never an error
};

struct FileGlobMatch {
  std::vector<std::filesystem::path> files;  // regular files, sorted
  std::vector<SkippedEntry> skipped;         // every other match, sorted
};

// Empty when nothing matches (a folder that does not exist included); throws FileGlobError
// "PATTERN: cannot read FOLDER: REASON" when a folder on the way exists but cannot be read.
// `what` names the kind of file in the skip reasons ("PDDL problem file").
FileGlobMatch match_file_glob(const std::string& pattern, const char* what = "file");
// The files only (the runner's run id hashes these; the stage reports what was skipped).
std::vector<std::filesystem::path> expand_file_glob(const std::string& pattern);

}  // namespace explica::formats
