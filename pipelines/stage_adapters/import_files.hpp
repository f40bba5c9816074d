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

// The problem files of a glob, sorted by name, without the domain file (a pattern such as
// "gripper/*.pddl" matches it too).  Throws cli::InputError when the set is empty.
std::vector<std::filesystem::path> problem_files_of_glob(const std::string& pattern, const std::filesystem::path& domain);
// Every *.pddl directly in `folder` but the domain, sorted by name.
std::vector<std::filesystem::path> problem_files_in_folder(const std::filesystem::path& folder,
                                                           const std::filesystem::path& domain);
// The files of a glob, sorted by name; throws cli::InputError when none.
std::vector<std::filesystem::path> files_of_glob(const std::string& pattern, const std::string& what);
// Every *.plan and *.soln directly in `folder`, sorted by name.
std::vector<std::filesystem::path> plan_files_in_folder(const std::filesystem::path& folder);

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
