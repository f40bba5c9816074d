#pragma once
// The file side of the import stages (stages/import.hpp is the pure side): which files a glob,
// a folder or a command line names, read into (name, text) pairs, and the two imports run on
// them.  Shared by the import_problems / import_plans adapters and by `explica import`, so a
// pipeline step and the command make the same records from the same files.
#include <filesystem>
#include <string>
#include <vector>

#include "formats/records.hpp"
#include "stages/import.hpp"

namespace explica::pipelines {

// Folder walks and globs say what they leave out (issue 33).  Every entry they would take by its
// name (*.pddl, *.plan, *.soln, a glob's match) but cannot read as a regular file — a symbolic
// link loop, a link to itself or to nothing, a FIFO, a device, a file that cannot be opened —
// is a line on stderr, "WHERE: skipped FILE: REASON", and then an error (exit 2) naming the first,
// unless `skip_unreadable` (--skip-unreadable; the stages' skip_unreadable parameter) is given.
// A folder among them is reported and never an error.  A folder walk also says, in one line,
// which entries it left out by their names ("left out 2 entries not named *.pddl: notes.txt, old/").

// The problem files of a glob, sorted by name, without the domain file (a pattern such as
// "gripper/*.pddl" matches it too).  Throws cli::InputError when the set is empty.
std::vector<std::filesystem::path> problem_files_of_glob(const std::string& pattern, const std::filesystem::path& domain,
                                                         bool skip_unreadable = false);
// Every *.pddl directly in `folder` but the domain, sorted by name.
std::vector<std::filesystem::path> problem_files_in_folder(const std::filesystem::path& folder,
                                                           const std::filesystem::path& domain,
                                                           bool skip_unreadable = false);
// The files of a glob, sorted by name; throws cli::InputError when none.
std::vector<std::filesystem::path> files_of_glob(const std::string& pattern, const std::string& what,
                                                 bool skip_unreadable = false);
// Every *.plan and *.soln directly in `folder`, sorted by name.
std::vector<std::filesystem::path> plan_files_in_folder(const std::filesystem::path& folder,
                                                        bool skip_unreadable = false);

// Reads each file whole (formats/text_file.hpp's bounds); throws cli::InputError naming the file.
stages::SourceFile read_source_file(const std::filesystem::path& path, const char* what);
std::vector<stages::SourceFile> read_source_files(const std::vector<std::filesystem::path>& paths, const char* what);

// The imports with their errors as cli::InputError (exit 2); warnings printed on stderr.
std::vector<formats::Problem> import_problem_files(const std::filesystem::path& domain,
                                                   const std::vector<std::filesystem::path>& problems,
                                                   const std::string& manifest, const std::string& id_from);
std::vector<formats::Plan> import_plan_files(const std::vector<formats::Problem>& problems,
                                             const std::vector<std::filesystem::path>& plans);

}  // namespace explica::pipelines
