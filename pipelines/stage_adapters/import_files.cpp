// Files for the import stages (see import_files.hpp).
#include "pipelines/stage_adapters/import_files.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <optional>
#include <system_error>

#include "formats/file_glob.hpp"
#include "formats/text_file.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines {

namespace fs = std::filesystem;

namespace {

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

std::vector<fs::path> sorted_files_in(const fs::path& folder, bool (*take)(const fs::path&)) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw cli::InputError("--dir " + folder.string() + ": not a folder");
  std::vector<fs::path> files;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && take(it->path())) files.push_back(it->path());
  if (ec) throw cli::InputError("--dir " + folder.string() + ": cannot read: " + ec.message());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) { return a.string() < b.string(); });
  return files;
}

}  // namespace

std::vector<fs::path> files_of_glob(const std::string& pattern, const std::string& what) {
  std::vector<fs::path> files;
  try {
    files = formats::expand_file_glob(pattern);
  } catch (const formats::FileGlobError& e) {
    throw cli::InputError(what + ": " + e.what());
  }
  if (files.empty()) throw cli::InputError(what + " '" + pattern + "' matches no file");
  return files;
}

std::vector<fs::path> problem_files_of_glob(const std::string& pattern, const fs::path& domain) {
  std::vector<fs::path> files = files_of_glob(pattern, "problems");
  files.erase(std::remove_if(files.begin(), files.end(), [&](const fs::path& f) { return same_file(f, domain); }), files.end());
  if (files.empty()) throw cli::InputError("problems '" + pattern + "' matches only the domain file");
  return files;
}

std::vector<fs::path> problem_files_in_folder(const fs::path& folder, const fs::path& domain) {
  auto files = sorted_files_in(folder, [](const fs::path& f) { return f.extension() == ".pddl"; });
  files.erase(std::remove_if(files.begin(), files.end(), [&](const fs::path& f) { return same_file(f, domain); }), files.end());
  return files;
}

std::vector<fs::path> plan_files_in_folder(const fs::path& folder) {
  return sorted_files_in(folder, [](const fs::path& f) { return stages::is_plan_file_name(f.filename().string()); });
}

stages::SourceFile read_source_file(const fs::path& path, const char* what) {
  try {
    return {path.string(), formats::read_text_file(path.string(), what)};
  } catch (const formats::TextFileError& e) {
    throw cli::InputError(e.what());
  }
}

std::vector<stages::SourceFile> read_source_files(const std::vector<fs::path>& paths, const char* what) {
  std::vector<stages::SourceFile> files;
  files.reserve(paths.size());
  for (const auto& p : paths) files.push_back(read_source_file(p, what));
  return files;
}

std::vector<formats::Problem> import_problem_files(const fs::path& domain, const std::vector<fs::path>& problems,
                                                   const std::string& manifest, const std::string& id_from) {
  if (problems.empty()) throw cli::InputError("no problem files to import");
  const stages::SourceFile domain_file = read_source_file(domain, "PDDL file");
  const std::vector<stages::SourceFile> problem_files = read_source_files(problems, "PDDL file");
  std::optional<stages::SourceFile> manifest_file;
  if (!manifest.empty()) manifest_file = read_source_file(manifest, "JSON file");
  stages::ImportProblemsParameters parameters;
  if (id_from == "name") parameters.id_from = stages::ProblemIdFrom::ProblemName;
  else if (id_from != "file") throw cli::InputError("problem ids come from 'file' or 'name', not '" + id_from + "'");
  try {
    auto imported = stages::import_problems(domain_file, problem_files, manifest_file ? &*manifest_file : nullptr, parameters);
    for (const auto& w : imported.warnings) fmt::print(stderr, "{}\n", w);
    return std::move(imported.problems);
  } catch (const stages::ImportError& e) {
    throw cli::InputError(e.what());
  }
}

std::vector<formats::Plan> import_plan_files(const std::vector<formats::Problem>& problems,
                                             const std::vector<fs::path>& plans) {
  if (plans.empty()) throw cli::InputError("no plan files to import");
  const std::vector<stages::SourceFile> plan_files = read_source_files(plans, "plan file");
  try {
    return stages::import_plans(problems, plan_files);
  } catch (const stages::ImportError& e) {
    throw cli::InputError(e.what());
  }
}

}  // namespace explica::pipelines
