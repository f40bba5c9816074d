// Output folders: checked, never created behind the user's back; stale temporaries removed by
// the runner only (output_paths.hpp).
#include "pipelines/endpoints/output_paths.hpp"

#include <CLI/CLI.hpp>

#include "formats/output_files.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines {
namespace fs = std::filesystem;

void require_output_folder(const fs::path& file, const std::string& option) {
  bool missing = false;
  const std::string problem = formats::output_folder_problem(file, &missing);
  if (problem.empty()) return;
  throw cli::InputError((option.empty() ? "" : option + " ") + file.string() + ": " + problem +
                        (missing ? " (create it first)" : ""));
}

CLI::Validator output_folder_exists(const std::string& option) {
  return CLI::Validator(
      [option](std::string& text) -> std::string {
        if (text != "-") require_output_folder(text, option);
        return {};
      },
      "");
}

bool is_interrupted_write_name(const std::string& name) { return formats::is_temporary_name(name); }

std::vector<fs::path> remove_stale_temporaries(const fs::path& folder) {
  return formats::remove_stale_temporaries_in(folder);
}

}  // namespace explica::pipelines
