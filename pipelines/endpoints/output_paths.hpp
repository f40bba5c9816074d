#pragma once
// Where outputs may go.  The pipeline runner creates its own output folder (out/NAME); nothing
// else creates folders: every command that writes a file checks, before any work, that the
// file's folder exists ("folder /x/y does not exist"), so a typo in -o is an error instead of a
// new directory tree.  The runner also removes, at start, the temporary files that interrupted
// writes left in its folder (NAME.tmp-PID or NAME.tmp-PID-N), unless their process is still
// alive.  The names, the folder check and the sweep are formats/output_files.hpp's; these are
// the command line's wording of them.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace explica::pipelines {

// Throws cli::InputError "OPTION FILE: folder DIR does not exist" unless FILE's folder (or the
// working directory, for a bare name) is an existing directory.
void require_output_folder(const std::filesystem::path& file, const std::string& option);

// The same check as a CLI11 validator on an output option, run while the command line is parsed.
CLI::Validator output_folder_exists(const std::string& option);

// True for NAME.tmp-PID and NAME.tmp-PID-N (NAME non-empty, PID and N decimal).
bool is_interrupted_write_name(const std::string& file_name);

// Removes the interrupted-write temporaries directly in `folder` whose writer is gone; returns
// their paths.
std::vector<std::filesystem::path> remove_stale_temporaries(const std::filesystem::path& folder);

}  // namespace explica::pipelines
