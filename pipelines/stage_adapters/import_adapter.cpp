// The import_problems and import_plans stages: a user's PDDL problems and IPC plan files as
// Problem and Plan records (stages/import.hpp says what is checked; import_files.hpp reads the
// files).  In a pipeline, `domain_file`, `manifest_file` and the `problems` / `plans` globs are
// relative to the pipeline file's folder, and the runner hashes every file they name into the
// step's run id, so editing one problem file reruns this step and what depends on it only.
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/stage_adapters/import_files.hpp"

namespace explica::pipelines {

namespace {

void require(const formats::Json& values, const std::string& stage, const std::string& key, const std::string& what) {
  if (!values.contains(key) || !values[key].is_string() || values[key].get<std::string>().empty())
    throw cli::InputError("stage " + stage + " needs parameter '" + key + "' (" + what + ")");
}

// Not part of the run id (identity false): when the step succeeds either way its output is the
// same, the records of the readable files, which are all the runner hashes.
ParameterSpec skip_unreadable_parameter() {
  ParameterSpec spec = boolean_parameter(
      "skip_unreadable", "false",
      "leave out, and name on stderr, matches that are not readable regular files (FIFOs, symbolic link loops, ...) "
      "instead of failing on them");
  spec.identity = false;
  return spec;
}

}  // namespace

StageKind import_problems_stage_kind() {
  StageKind k;
  k.name = "import_problems";
  k.version = 1;
  k.summary = "PDDL problem files of one domain as Problem records, each parsed, checked and grounded first; no input";
  k.inputs = {};
  k.output_type = "Problem";
  k.sharding = StageSharding::whole();  // reads the user's files (and so runs in the coordinator)
  k.parameters = {
      file_parameter("domain_file", "(required)", "the PDDL domain, relative to the pipeline file's folder"),
      file_glob_parameter("problems", "(required)",
                          "glob of the problem files, relative to the pipeline file's folder (the domain file is "
                          "left out when it matches); every file's name and content enter the run id"),
      file_parameter("manifest_file", "", "observer manifest: the public goal G of some problems (stages/import.hpp)"),
      choice_parameter("problem_id", {"file", "name"}, "file",
                       "file: the file name without extension; name: the problem's (problem NAME)"),
      skip_unreadable_parameter(),
  };
  k.check_combination = [](const formats::Json& values) {
    require(values, "import_problems", "domain_file", "the PDDL domain file");
    require(values, "import_problems", "problems", "a glob such as \"problems/*.pddl\"");
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    const std::string domain = p.require<std::string>("domain_file");
    const std::string pattern = p.require<std::string>("problems");
    const std::string manifest = p.get<std::string>("manifest_file");
    const std::string id_from = p.get<std::string>("problem_id");
    const bool skip_unreadable = p.get<bool>("skip_unreadable");
    p.finish();
    // Every file read and checked before the output is opened: a bad one leaves no output.
    const auto problems = import_problem_files(domain, problem_files_of_glob(pattern, domain, skip_unreadable), manifest, id_from);
    auto sink = open_sink<formats::Problem>(run.output, run.header_parameters);
    for (const auto& problem : problems) sink->put(problem);
    sink->close();
  };
  return k;
}

StageKind import_plans_stage_kind() {
  StageKind k;
  k.name = "import_plans";
  k.version = 1;
  k.summary = "IPC plan files (PROBLEM.plan, PROBLEM.N.plan, .soln) matched to their problems by name, each validated; "
              "Plan records";
  k.inputs = {{"problems", "Problem"}};
  k.output_type = "Plan";
  k.sharding = StageSharding::whole();  // reads the user's plan files (so runs in the coordinator)
  k.parameters = {
      file_glob_parameter("plans", "(required)",
                          "glob of the plan files, relative to the pipeline file's folder; every file's name and "
                          "content enter the run id"),
      skip_unreadable_parameter(),
  };
  k.check_combination = [](const formats::Json& values) {
    require(values, "import_plans", "plans", "a glob such as \"plans/*.plan\"");
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    const std::string pattern = p.require<std::string>("plans");
    const bool skip_unreadable = p.get<bool>("skip_unreadable");
    p.finish();
    std::vector<formats::Problem> problems;
    auto source = open_source<formats::Problem>(run.input("problems"));
    for (formats::Problem problem; source->next(problem);) problems.push_back(problem);
    const auto plans = import_plan_files(problems, files_of_glob(pattern, "plans", skip_unreadable));
    auto sink = open_sink<formats::Plan>(run.output, run.header_parameters);
    for (const auto& plan : plans) sink->put(plan);
    sink->close();
  };
  return k;
}

}  // namespace explica::pipelines
