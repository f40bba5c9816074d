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

bool by_name(const fs::path& a, const fs::path& b) { return a.string() < b.string(); }

// The skip lines on stderr, then the error for the first entry that is not a folder, unless
// skip_unreadable.
void report_skipped(const std::string& where, std::vector<formats::SkippedEntry> skipped, bool skip_unreadable) {
  std::sort(skipped.begin(), skipped.end(), [](const auto& a, const auto& b) { return by_name(a.path, b.path); });
  for (const auto& s : skipped) fmt::print(stderr, "{}: skipped {}: {}\n", where, s.path.string(), s.reason);
  if (skip_unreadable) return;
  for (const auto& s : skipped)
    if (!s.folder)
      throw cli::InputError(s.path.string() + ": " + s.reason + " (--skip-unreadable leaves such entries out)");
}

// The entries of `folder` that `take` names, sorted; the others said in one line.
std::vector<fs::path> sorted_files_in(const fs::path& folder, bool (*take)(const fs::path&), const char* what,
                                      const char* pattern, bool skip_unreadable) {
  const std::string where = "--dir " + folder.string();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw cli::InputError(where + ": not a folder");
  std::vector<fs::path> files;
  std::vector<formats::SkippedEntry> skipped;
  std::vector<std::string> others;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& entry = it->path();
    if (!take(entry)) {
      std::error_code type_error;
      others.push_back(entry.filename().string() + (it->is_directory(type_error) ? "/" : ""));
    } else if (const auto why = formats::unreadable_entry(entry.string(), what)) {
      skipped.push_back({entry, why->reason, why->folder});
    } else {
      files.push_back(entry);
    }
  }
  if (ec) throw cli::InputError(where + ": cannot read: " + ec.message());
  std::sort(files.begin(), files.end(), by_name);
  if (!others.empty()) {  // decided: one line, at most 10 names, for entries the walk never meant to read
    std::sort(others.begin(), others.end());
    std::string names;
    for (std::size_t k = 0; k < others.size() && k < 10; ++k) names += (k ? ", " : "") + others[k];
    if (others.size() > 10) names += fmt::format(", ... ({} more)", others.size() - 10);
    fmt::print(stderr, "{}: left out {} {} not named {}: {}\n", where, others.size(),
               others.size() == 1 ? "entry" : "entries", pattern, names);
  }
  report_skipped(where, std::move(skipped), skip_unreadable);
  return files;
}

}  // namespace

std::vector<fs::path> files_of_glob(const std::string& pattern, const std::string& what, bool skip_unreadable) {
  formats::FileGlobMatch match;
  try {
    match = formats::match_file_glob(pattern, what == "plans" ? "plan file" : "PDDL problem file");
  } catch (const formats::FileGlobError& e) {
    throw cli::InputError(what + ": " + e.what());
  }
  report_skipped(what + " '" + pattern + "'", std::move(match.skipped), skip_unreadable);
  if (match.files.empty()) throw cli::InputError(what + " '" + pattern + "' matches no file");
  return match.files;
}

std::vector<fs::path> problem_files_of_glob(const std::string& pattern, const fs::path& domain, bool skip_unreadable) {
  std::vector<fs::path> files = files_of_glob(pattern, "problems", skip_unreadable);
  files.erase(std::remove_if(files.begin(), files.end(), [&](const fs::path& f) { return same_file(f, domain); }), files.end());
  if (files.empty()) throw cli::InputError("problems '" + pattern + "' matches only the domain file");
  return files;
}

std::vector<fs::path> problem_files_in_folder(const fs::path& folder, const fs::path& domain, bool skip_unreadable) {
  auto files = sorted_files_in(
      folder, [](const fs::path& f) { return f.extension() == ".pddl"; }, "PDDL problem file", "*.pddl",
      skip_unreadable);
  files.erase(std::remove_if(files.begin(), files.end(), [&](const fs::path& f) { return same_file(f, domain); }), files.end());
  return files;
}

std::vector<fs::path> plan_files_in_folder(const fs::path& folder, bool skip_unreadable) {
  return sorted_files_in(
      folder, [](const fs::path& f) { return stages::is_plan_file_name(f.filename().string()); }, "plan file",
      "*.plan or *.soln", skip_unreadable);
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
