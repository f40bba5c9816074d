#pragma once
// A pipeline definition (pipelines/NAME.toml): its steps in order, each a stage kind with its
// parameters (seeds included), its inputs (earlier steps' outputs, or files) and its output file.
//
//   name = "quickstart"
//   output_dir = "out/quickstart"          # relative to the working directory
//   [[steps]]
//   id = "problems"
//   stage = "generate"
//   output = "problems.rec"                # relative to output_dir
//   parameters = { domain = "rover", count = 40, seed = 7 }
//   [[steps]]
//   id = "plans"
//   stage = "solve"
//   inputs = { problems = "problems" }     # role = step id, or "file:PATH" (relative to the .toml)
//   [steps.slurm]                          # with run --slurm: this step's resources
//   mem = "4G"                             # (keys: runner/slurm_resources.hpp)
//   [[steps]]                              # one step per value: plans_1, plans_2, ...
//   id = "plans_{level}"
//   foreach = { level = [1, 2] }
//   ...
//   [[reports]]
//   id = "fig3"
//   kind = "prediction_ratio"
//   inputs = { "1" = "scores_1", "2" = "scores_2" }
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "formats/json_view.hpp"

namespace explica::pipelines {

// Limits of a pipeline file: steps after foreach expansion, include nesting, name length, size.
inline constexpr std::size_t kMaxPipelineSteps = 10'000;
inline constexpr int kMaxIncludeDepth = 8;
inline constexpr std::size_t kMaxNameLength = 128;
inline constexpr std::uintmax_t kMaxPipelineFileBytes = 1 << 20;

struct StepDefinition {
  std::string id;
  std::string stage;
  std::map<std::string, std::string> inputs;  // role -> step id or "file:PATH"
  std::string output;
  nlohmann::json parameters;                  // canonical (sorted keys)
  nlohmann::json slurm;                       // [steps.slurm]: runner/slurm_resources.hpp's keys (run --slurm)
};

// A report drawn after the steps ran (pipelines/reports/reports.hpp): tables, plots and a page.
struct ReportDefinition {
  std::string id;
  std::string kind;   // prediction_ratio, selection, synthesis, plan_cost, blocks, summary
  std::string title;
  std::vector<std::pair<std::string, std::string>> inputs;  // label (e.g. the level) -> step id
  nlohmann::json options;
};

struct PipelineDefinition {
  std::string name;
  std::string description;
  std::filesystem::path source;  // the .toml it came from
  std::filesystem::path output_dir;
  std::string report_page = "report.md";  // in output_dir; NAME-report.md when the folder is another pipeline's
  std::vector<StepDefinition> steps;
  std::vector<ReportDefinition> reports;

  const StepDefinition* find(const std::string& id) const;
};

// NAME, NAME.toml or a path; looked up as given, then under pipelines/ of the working directory
// and of the source tree.
std::filesystem::path resolve_pipeline_path(const std::string& name);
PipelineDefinition load_pipeline(const std::filesystem::path& path);

// "--set step.key=value" overrides; value parsed as TOML/JSON scalar when it looks like one, and
// checked against the stage's parameters at once.
void apply_override(PipelineDefinition& pipeline, const std::string& assignment);

// After the overrides: every step's parameters together (a range's min <= max, ...), since one
// --set may only make sense with the next.
void check_pipeline_parameters(const PipelineDefinition& pipeline);

// Step ids, output names, report ids and pipeline names name files in the output folder: 1-128
// characters of [A-Za-z0-9_.-], not starting with '.' (so no '..', '/', control bytes, hidden
// files).  Throws cli::InputError "WHAT 'NAME' ...: names must be ...".
void check_file_name(const std::string& what, const std::string& name);

}  // namespace explica::pipelines
