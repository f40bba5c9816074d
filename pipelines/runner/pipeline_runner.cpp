#include "pipelines/runner/pipeline_runner.hpp"

#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "formats/content_hash.hpp"
#include "formats/dataset_manifest.hpp"
#include "formats/record_file_reader.hpp"
#include "pipelines/runner/output_paths.hpp"
#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::pipelines {
namespace {

namespace fs = std::filesystem;

struct ResolvedStep {
  const StepDefinition* step = nullptr;
  const StageKind* kind = nullptr;
  std::map<std::string, fs::path> inputs;
  std::map<std::string, std::string> input_hashes;  // empty when an input does not exist yet
  fs::path output;
  std::string run_id;
  nlohmann::json identity;  // what the run id hashes; also stamped into the output header
  nlohmann::json parameters;  // as given to the stage (file parameters resolved)
};

fs::path manifest_path(const PipelineDefinition& p) { return p.output_dir / "manifest.json"; }

std::string content_hash_of(const fs::path& file) {
  if (!fs::exists(file)) return {};
  return formats::RecordFileReader::read_header_and_footer(file).second.content_hash;
}

ResolvedStep resolve(const PipelineDefinition& p, const StepDefinition& step) {
  ResolvedStep r;
  r.step = &step;
  r.kind = find_stage_kind(step.stage);
  r.output = p.output_dir / step.output;
  nlohmann::json inputs = nlohmann::json::object();
  bool all_inputs_exist = true;
  for (const auto& [role, source] : step.inputs) {
    fs::path path = source.rfind("file:", 0) == 0 ? p.source.parent_path() / source.substr(5)
                                                  : p.output_dir / p.find(source)->output;
    r.inputs[role] = path;
    std::string hash;
    try {
      hash = content_hash_of(path);
    } catch (const formats::RecordFileError&) {
      hash.clear();  // a damaged input counts as missing: its producer reruns
    }
    if (hash.empty()) all_inputs_exist = false;
    r.input_hashes[role] = hash;
    inputs[role] = hash;
  }
  r.identity = {{"stage", r.kind->name}, {"stage_version", r.kind->version}, {"parameters", step.parameters},
                {"inputs", inputs}};
  // Parameters naming a file ("labels_file") are inputs too: their content joins the run id, and
  // the stage gets the path resolved against the pipeline's folder.
  r.parameters = step.parameters;
  for (auto& [key, value] : r.parameters.items()) {
    if (key.size() < 5 || key.compare(key.size() - 5, 5, "_file") != 0 || !value.is_string()) continue;
    fs::path file = value.get<std::string>();
    if (file.is_relative()) file = p.source.parent_path() / file;
    std::ifstream in(file, std::ios::binary);
    if (!in) throw cli::InputError("step " + step.id + ": cannot read " + key + " " + file.string());
    const std::string bytes{std::istreambuf_iterator<char>(in), {}};
    r.identity["files"][key] = formats::content_hash_hex(bytes);
    value = file.string();
  }
  if (all_inputs_exist) r.run_id = formats::content_hash_hex(r.identity.dump());
  return r;
}

bool output_matches(const formats::ManifestEntry& entry, const fs::path& output) {
  try {
    return content_hash_of(output) == entry.content_hash;
  } catch (const formats::RecordFileError&) {
    return false;
  }
}

StepStatus status_of(const ResolvedStep& r, const formats::DatasetManifest& m) {
  StepStatus s{r.step->id, StepState::Missing, "", r.run_id};
  if (r.run_id.empty()) {
    s.state = StepState::Blocked;
    s.reason = "waits for an input that is not made yet";
    return s;
  }
  const auto it = m.steps.find(r.step->id);
  if (it == m.steps.end()) {
    s.reason = "never run";
    return s;
  }
  if (!output_matches(it->second, r.output)) {
    s.state = StepState::Missing;
    s.reason = "output missing or changed since it was made";
    return s;
  }
  if (it->second.run_id != r.run_id) {
    s.state = StepState::Stale;
    s.reason = it->second.stage_version != r.kind->version ? "stage version changed" : "parameters or inputs changed";
    return s;
  }
  s.state = StepState::Fresh;
  s.reason = "up to date";
  return s;
}

void execute(const PipelineDefinition& p, const ResolvedStep& r, formats::DatasetManifest& manifest,
             StepExecutor& executor) {
  StageRun run{{}, Endpoint{Endpoint::Kind::File, r.output.string()}, StageParameters(r.kind->name, r.parameters, r.kind->parameters), ""};
  for (const auto& [role, path] : r.inputs) run.inputs[role] = Endpoint{Endpoint::Kind::File, path.string()};
  nlohmann::json header = r.identity;
  header["pipeline"] = p.name;
  header["step"] = r.step->id;
  header["run_id"] = r.run_id;
  run.header_parameters = header.dump();
  fmt::print(stderr, "[{}] running stage {} -> {}\n", r.step->id, r.kind->name, r.output.string());
  const auto start = std::chrono::steady_clock::now();
  executor.execute(*r.kind, run, StepExecution{p.name, r.step->id, r.run_id});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto footer = formats::RecordFileReader::read_header_and_footer(r.output).second;
  // Throughput of the step: records read (every input's footer) and written, per second.
  std::uint64_t read = 0;
  for (const auto& [role, path] : r.inputs) read += formats::RecordFileReader::read_header_and_footer(path).second.record_count;
  const double per_second = seconds > 0 ? 1.0 / seconds : 0.0;
  const std::string rate =
      r.inputs.empty() ? fmt::format("{:.0f} records/s", double(footer.record_count) * per_second)
                       : fmt::format("from {}: {:.0f} records/s in, {:.0f} out", read, double(read) * per_second,
                                     double(footer.record_count) * per_second);
  fmt::print(stderr, "[{}] {} records in {:.2f} s ({}), content {}\n", r.step->id, footer.record_count, seconds, rate,
             footer.content_hash);
  manifest.steps[r.step->id] = formats::ManifestEntry{r.kind->name, r.kind->version, r.run_id,
                                                      fs::relative(r.output, p.output_dir).string(),
                                                      footer.content_hash, footer.record_count, seconds};
  manifest.save(manifest_path(p));
}

}  // namespace

std::vector<StepStatus> pipeline_status(const PipelineDefinition& p) {
  const auto manifest = formats::DatasetManifest::load(manifest_path(p));
  std::vector<StepStatus> out;
  for (const auto& step : p.steps) out.push_back(status_of(resolve(p, step), manifest));
  return out;
}

int run_pipeline(const PipelineDefinition& p, const RunOptions& options) {
  // The runner makes its own output folder (nothing else creates folders), and clears the
  // temporaries that interrupted writes left there.  A dry run touches nothing.
  if (!options.dry_run) {
    fs::create_directories(p.output_dir);
    for (const auto& file : remove_stale_temporaries(p.output_dir))
      fmt::print(stderr, "removed {}, left by an interrupted write\n", file.string());
  }
  auto manifest = formats::DatasetManifest::load(manifest_path(p));
  manifest.pipeline = p.name;
  LocalStepExecutor local;
  StepExecutor& executor = options.executor ? *options.executor : local;
  int ran = 0;
  for (const auto& step : p.steps) {
    if (!options.only.empty() && std::find(options.only.begin(), options.only.end(), step.id) == options.only.end()) {
      continue;
    }
    // Resolve after the previous steps ran: their outputs' hashes are this step's inputs.
    const ResolvedStep r = resolve(p, step);
    if (r.run_id.empty() && options.dry_run) {
      fmt::print(stderr, "[{}] would run once its inputs are made\n", step.id);
      continue;
    }
    if (r.run_id.empty()) throw cli::InputError("step " + step.id + ": an input does not exist (run the steps before it)");
    const StepStatus s = status_of(r, manifest);
    if (s.state == StepState::Fresh && !options.force) {
      fmt::print(stderr, "[{}] up to date\n", step.id);
      continue;
    }
    if (options.dry_run) {
      fmt::print(stderr, "[{}] would run: {}\n", step.id, s.reason);
      continue;
    }
    execute(p, r, manifest, executor);
    ++ran;
  }
  return ran;
}

void run_single_stage(const std::string& kind_name, const std::map<std::string, std::string>& inputs,
                      const std::string& output, const nlohmann::json& parameters) {
  const StageKind* kind = find_stage_kind(kind_name);
  if (!kind) throw cli::InputError("unknown stage '" + kind_name + "' (explica stages lists them)");
  StageRun run{{}, Endpoint::parse(output), StageParameters(kind->name, parameters, kind->parameters), ""};
  if (run.output.is_file()) require_output_folder(run.output.location, "-o");
  nlohmann::json input_hashes = nlohmann::json::object();
  for (const auto& [role, text] : inputs) {
    bool known = false;
    for (const auto& r : kind->inputs) known = known || r.role == role;
    if (!known) throw cli::InputError("stage " + kind->name + " has no input '" + role + "'");
    run.inputs[role] = Endpoint::parse(text);
    input_hashes[role] = run.inputs[role].is_file() ? content_hash_of(text) : "stream:" + text;
  }
  for (const auto& r : kind->inputs)
    if (!r.optional && !run.inputs.count(r.role)) throw cli::InputError("stage " + kind->name + " needs --in " + r.role + "=...");
  nlohmann::json header = {{"stage", kind->name}, {"stage_version", kind->version}, {"parameters", parameters},
                           {"inputs", input_hashes}};
  run.header_parameters = header.dump();
  kind->run(run);
}

}  // namespace explica::pipelines
