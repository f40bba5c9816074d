// explica import problems | plans: a user's own PDDL problems and IPC plan files as Problem and
// Plan records (issue 22), the same records as the import_problems / import_plans pipeline
// stages make (stage_adapters/import_files.hpp; the checks are stages/import.hpp's).
//
//   explica import problems DOMAIN [PROBLEM...] [--dir DIR] [--manifest FILE] [--id-from file|name] -o OUT
//   explica import plans PROBLEMS.rec [PLAN...] [--dir DIR] -o OUT
//
// Decisions: the problems are the PROBLEM arguments in the order given, then (with --dir) every
// *.pddl directly in DIR but DOMAIN, in name order.  `import plans` takes no DOMAIN: the Problem
// records carry the domain text, and a second copy could disagree with it; its plans are the
// PLAN arguments, then every *.plan / *.soln of --dir in name order.  Every file is read and
// checked before OUT is opened, so a failed import writes nothing.  Exit 0, or 2 for any bad
// input (the message "FILE:LINE: ...").
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "formats/json_view.hpp"
#include "formats/record_file_stream.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/stage_adapters/import_files.hpp"

namespace explica::cli {
namespace {

namespace fs = std::filesystem;

struct ImportProblemsArguments {
  std::string domain, dir, manifest, id_from = "file", output;
  std::vector<std::string> problems;
  bool skip_unreadable = false;
};

struct ImportPlansArguments {
  std::string problems, dir, output;
  std::vector<std::string> plans;
  bool skip_unreadable = false;
};

int import_problems(const ImportProblemsArguments& a) {
  std::vector<fs::path> files(a.problems.begin(), a.problems.end());
  if (!a.dir.empty()) {
    const auto in_dir = pipelines::problem_files_in_folder(a.dir, a.domain, a.skip_unreadable);
    if (in_dir.empty()) throw InputError("--dir " + a.dir + ": no *.pddl file but the domain");
    files.insert(files.end(), in_dir.begin(), in_dir.end());
  }
  if (files.empty()) throw InputError("import problems: give PROBLEM files or --dir DIR");
  const auto problems = pipelines::import_problem_files(a.domain, files, a.manifest, a.id_from);
  formats::Json header;
  header["stage"] = "import_problems";
  header["domain"] = fs::path(a.domain).filename().string();
  header["problem_id"] = a.id_from;
  if (!a.manifest.empty()) header["manifest"] = fs::path(a.manifest).filename().string();
  formats::RecordFileSink<formats::Problem> sink(a.output, header.dump());
  for (const auto& p : problems) sink.put(p);
  sink.close();
  std::size_t with_hidden = 0;
  for (const auto& p : problems) with_hidden += p.hidden_goal.empty() ? 0 : 1;
  fmt::print(stderr, "{}: {} problems of domain {}{}\n", a.output, problems.size(),
             problems.empty() ? std::string("?") : problems.front().domain_name,
             with_hidden ? fmt::format(" ({} with a hidden goal, from {})", with_hidden, a.manifest) : std::string());
  return kExitOk;
}

int import_plans(const ImportPlansArguments& a) {
  std::vector<fs::path> files(a.plans.begin(), a.plans.end());
  if (!a.dir.empty()) {
    const auto in_dir = pipelines::plan_files_in_folder(a.dir, a.skip_unreadable);
    if (in_dir.empty()) throw InputError("--dir " + a.dir + ": no *.plan or *.soln file");
    files.insert(files.end(), in_dir.begin(), in_dir.end());
  }
  if (files.empty()) throw InputError("import plans: give PLAN files or --dir DIR");
  std::vector<formats::Problem> problems;
  try {
    formats::RecordFileSource<formats::Problem> source(a.problems);
    for (formats::Problem p; source.next(p);) problems.push_back(p);
  } catch (const formats::RecordFileError& e) {
    throw InputError(e.what());
  }
  const auto plans = pipelines::import_plan_files(problems, files);
  formats::Json header;
  header["stage"] = "import_plans";
  header["problems"] = fs::path(a.problems).filename().string();
  formats::RecordFileSink<formats::Plan> sink(a.output, header.dump());
  for (const auto& p : plans) sink.put(p);
  sink.close();
  fmt::print(stderr, "{}: {} valid plans of {} problems\n", a.output, plans.size(), problems.size());
  return kExitOk;
}

const CommandRegistration registration(22, [](CLI::App& app, int& exit_code) {
  auto* import_cmd = app.add_subcommand(
      "import", "Your own domain's files as records: PDDL problems (Problem records), IPC plan files (Plan records)");
  import_cmd->require_subcommand(1);

  auto pa = std::make_shared<ImportProblemsArguments>();
  auto* problems_cmd = import_cmd->add_subcommand(
      "problems",
      "PDDL problem files of one domain as Problem records.  Every file is parsed, checked against the domain (its "
      "(:domain NAME), predicates, objects and their types) and grounded before anything is written.\n"
      "problem_id: the file name without extension (--id-from name: the problem's own name); group_id = problem_id; "
      "public goal: the problem's goal, or the subset a --manifest gives.  Exit 0, or 2 with FILE:LINE for bad input.");
  problems_cmd->add_option("DOMAIN", pa->domain, "PDDL domain file")->required();
  problems_cmd->add_option("PROBLEM", pa->problems, "PDDL problem files, in this order");
  problems_cmd->add_option("--dir", pa->dir,
                           "also every *.pddl in this folder but DOMAIN, in name order; what it leaves out is said on "
                           "stderr, and a *.pddl entry it cannot read (a FIFO, a symbolic link loop, ...) is an error");
  problems_cmd->add_flag("--skip-unreadable", pa->skip_unreadable,
                         "with --dir: leave out (and name on stderr) *.pddl entries that are not readable regular files");
  problems_cmd->add_option("--manifest", pa->manifest,
                           "observer manifest (JSON): {\"problems\": [{\"problem_id\": \"prob01\", \"public_goal\": "
                           "[\"(at ball1 roomb)\"], \"group_id\": \"...\"}]}; the rest of the goal is hidden");
  problems_cmd->add_option("--id-from", pa->id_from, "file (default): ids from file names; name: from (problem NAME)")
      ->check(CLI::IsMember({"file", "name"}));
  problems_cmd->add_option("-o,--output", pa->output, "output record file of Problem records")
      ->required()
      ->check(pipelines::output_folder_exists("-o"));
  on_run(problems_cmd, exit_code, [pa] { return import_problems(*pa); });

  auto pl = std::make_shared<ImportPlansArguments>();
  auto* plans_cmd = import_cmd->add_subcommand(
      "plans",
      "IPC plan files as Plan records, matched to the problems by name: PROBLEM.plan or PROBLEM.soln (one plan), "
      "PROBLEM.TAG.plan or PROBLEM.TAG.soln (several: PROBLEM.1.plan, ...).  Each plan is validated against its "
      "problem as `explica validate` does; an invalid one is an error naming the file, the line of the step and the "
      "precondition.  Exit 0, or 2 for bad input.");
  plans_cmd->add_option("PROBLEMS", pl->problems, "record file of Problem records (from `explica import problems`)")
      ->required();
  plans_cmd->add_option("PLAN", pl->plans, "plan files, one (action args...) per line; ';' comments, '; cost = N'");
  plans_cmd->add_option("--dir", pl->dir,
                        "also every *.plan and *.soln in this folder, in name order; what it leaves out is said on "
                        "stderr, and a plan entry it cannot read (a FIFO, a symbolic link loop, ...) is an error");
  plans_cmd->add_flag("--skip-unreadable", pl->skip_unreadable,
                      "with --dir: leave out (and name on stderr) plan entries that are not readable regular files");
  plans_cmd->add_option("-o,--output", pl->output, "output record file of Plan records")
      ->required()
      ->check(pipelines::output_folder_exists("-o"));
  on_run(plans_cmd, exit_code, [pl] { return import_plans(*pl); });
});

}  // namespace
}  // namespace explica::cli
