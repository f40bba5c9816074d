// explica run | status | stage | stages: pipelines, dataset versioning, single stages.
#include <fmt/core.h>

#include "pipelines/commands/command_registry.hpp"
#include "pipelines/runner/pipeline_runner.hpp"
#include "pipelines/reports/reports.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/security/key_material.hpp"
#include "pipelines/security/secure_participant.hpp"
#include "pipelines/distributed/distributed_executor.hpp"

namespace explica::cli {
namespace {

using namespace explica::pipelines;

struct RunArguments {
  std::vector<std::string> pipelines;
  std::vector<std::string> overrides;
  std::vector<std::string> only;
  std::string output_dir;
  bool force = false;
  bool dry_run = false;
  bool distributed = false;                    // --distributed: stale steps go to `explica worker`s
  std::string secure;                          // --secure: DDS Security identity of the coordinator
  explica::distributed::DistributedOptions distribution;
};

PipelineDefinition load(const std::string& name, const RunArguments& a) {
  PipelineDefinition p = load_pipeline(resolve_pipeline_path(name));
  if (!a.output_dir.empty()) p.output_dir = a.output_dir;
  for (const auto& o : a.overrides) apply_override(p, o);
  check_pipeline_parameters(p);
  check_report_kinds(p);
  return p;
}

int run(const RunArguments& a) {
  // Every pipeline is loaded and checked (parameters, overrides, names) before any step runs.
  std::vector<PipelineDefinition> pipelines;
  for (const auto& name : a.pipelines) pipelines.push_back(load(name, a));
  for (const auto& id : a.only) {
    bool known = false;
    for (const auto& p : pipelines) known = known || p.find(id);
    if (!known) throw InputError("--only " + shown_value(nlohmann::json(id)) + ": no such step");
  }
  std::unique_ptr<explica::distributed::DistributedStepExecutor> distributed;
  if (!a.secure.empty() && !a.distributed) throw InputError("--secure needs --distributed (a local run uses no DDS)");
  if (!a.secure.empty() && !a.dry_run) {
    try {
      security::use_secure_identity(a.secure, "explica run --distributed", "coordinator");
    } catch (const security::SecurityError& e) {
      throw InputError(std::string("--secure: ") + e.what());
    }
  }
  if (a.distributed && !a.dry_run) distributed = std::make_unique<explica::distributed::DistributedStepExecutor>(a.distribution);
  for (const auto& p : pipelines) {
    fmt::print(stderr, "pipeline {}: {} steps, output in {}\n", p.name, p.steps.size(), p.output_dir.string());
    RunOptions options{a.force, a.only, a.dry_run};
    options.executor = distributed.get();
    const int ran = run_pipeline(p, options);
    if (!a.dry_run && a.only.empty()) write_reports(p);
    fmt::print(stderr, "pipeline {}: {} of {} steps ran, the rest were up to date\n", p.name, ran, p.steps.size());
  }
  return kExitOk;
}

int status(const RunArguments& a) {
  bool all_fresh = true;
  std::vector<PipelineDefinition> pipelines;
  for (const auto& name : a.pipelines) pipelines.push_back(load(name, a));
  for (const auto& p : pipelines) {
    for (const auto& s : pipeline_status(p)) {
      const char* state = s.state == StepState::Fresh ? "fresh" : s.state == StepState::Stale ? "stale"
                        : s.state == StepState::Missing ? "missing" : "blocked";
      fmt::print("{:<24} {:<8} {}\n", s.id, state, s.reason);
      all_fresh = all_fresh && s.state == StepState::Fresh;
    }
  }
  return all_fresh ? kExitOk : kExitNegative;
}

struct StageArguments {
  std::string kind;
  std::vector<std::string> inputs;      // role=endpoint
  std::string output;
  std::vector<std::string> parameters;  // key=value
  std::string secure;                   // DDS Security identity folder for dds:// endpoints
};

int stage(const StageArguments& a) {
  std::map<std::string, std::string> inputs;
  for (const auto& text : a.inputs) {
    const auto eq = text.find('=');
    if (eq == std::string::npos) throw InputError("--in wants ROLE=FILE or ROLE=dds://TOPIC, got '" + text + "'");
    inputs[text.substr(0, eq)] = text.substr(eq + 1);
  }
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& text : a.parameters) {
    const auto eq = text.find('=');
    if (eq == std::string::npos) throw InputError("-p wants KEY=VALUE, got '" + text + "'");
    parameters[text.substr(0, eq)] = parameter_value_from_text(text.substr(eq + 1));
  }
  if (!a.secure.empty()) {
    try {
      security::use_secure_identity(a.secure, "explica stage");
    } catch (const security::SecurityError& e) {
      throw InputError(std::string("--secure: ") + e.what());
    }
  }
  run_single_stage(a.kind, inputs, a.output, parameters);
  return kExitOk;
}

int list_stages() {
  for (const auto* kind : stage_kinds()) {
    std::string inputs;
    for (const auto& r : kind->inputs) inputs += (inputs.empty() ? "" : ", ") + r.role + ":" + r.record_type + (r.optional ? "?" : "");
    fmt::print("{:<12} v{}  ({}) -> {}\n    {}\n", kind->name, kind->version, inputs, kind->output_type, kind->summary);
    for (const auto& spec : kind->parameters)
      fmt::print("    {} ({}): {}; {}\n", spec.name, spec.default_text, spec.help, spec.allowed());
    if (!kind->parameters_help.empty()) fmt::print("{}\n", kind->parameters_help);
  }
  return kExitOk;
}

const CommandRegistration registration(50, [](CLI::App& app, int& exit_code) {
  auto a = std::make_shared<RunArguments>();
  auto* run_cmd = app.add_subcommand(
      "run", "Run pipelines (pipelines/NAME.toml): every step whose parameters, stage version or inputs changed "
             "since its output was made, and nothing else");
  run_cmd->add_option("PIPELINE", a->pipelines, "pipeline name or .toml path")->required();
  run_cmd->add_option("--set", a->overrides, "override a parameter: STEP.PARAMETER=VALUE (repeatable)");
  run_cmd->add_option("--only", a->only, "run only these step ids");
  run_cmd->add_option("--out", a->output_dir, "output folder instead of the pipeline's output_dir");
  run_cmd->add_flag("--force", a->force, "rerun every step even when up to date");
  run_cmd->add_flag("--dry-run", a->dry_run, "print what would run, run nothing");
  // --distributed (pipelines/distributed/distributed_executor.hpp): the same runner, stale steps
  // handed to `explica worker` processes over DDS; outputs byte-identical to a local run's.
  run_cmd->add_flag("--distributed", a->distributed,
                    "hand the steps that run to `explica worker` processes over DDS (record-wise stages in shards, "
                    "whole-input ones to one worker); outputs are byte-identical to a local run's. Fails (exit 2, "
                    "finished steps kept) when no worker is alive for --wait seconds");
  run_cmd->add_option("--domain", a->distribution.domain_id, "with --distributed: DDS domain id, 0..230 (default 0)")
      ->check(CLI::Range(0u, 230u));
  run_cmd->add_option("--min-workers", a->distribution.min_workers,
                      "with --distributed: workers to wait for before the first step (default 1)")
      ->check(CLI::Range(1u, 10000u));
  run_cmd->add_option("--shard-size", a->distribution.shard_size,
                      "with --distributed: input records per shard of a record-wise step (default 25)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 32));
  run_cmd->add_option("--wait", a->distribution.wait_seconds,
                      "with --distributed: seconds without any worker (or below --min-workers at the start) before "
                      "the run stops (default 60)")
      ->check(CLI::Range(0.0, 1e7));
  run_cmd->add_option("--secure", a->secure,
                      "with --distributed: DDS Security with this coordinator identity folder (`explica dds keys "
                      "init DIR --hosts coordinator,worker1,...`): only workers of the same key folder get work");
  on_run(run_cmd, exit_code, [a] { return run(*a); });

  auto* status_cmd = app.add_subcommand(
      "status", "Show which steps of a pipeline's dataset are fresh, stale or missing (exit 1 if any is not fresh)");
  status_cmd->add_option("PIPELINE", a->pipelines, "pipeline name or .toml path")->required();
  status_cmd->add_option("--set", a->overrides, "as for run");
  status_cmd->add_option("--out", a->output_dir, "as for run");
  on_run(status_cmd, exit_code, [a] { return status(*a); });

  auto s = std::make_shared<StageArguments>();
  auto* stage_cmd = app.add_subcommand(
      "stage", "Run one stage on explicit endpoints: record files or dds://TOPIC streams (for distributing a "
               "pipeline's stages across processes or machines)");
  stage_cmd->add_option("KIND", s->kind, "stage kind (explica stages lists them)")->required();
  stage_cmd->add_option("--in", s->inputs, "ROLE=FILE or ROLE=dds://TOPIC (repeatable)");
  stage_cmd->add_option("-o,--out", s->output, "FILE or dds://TOPIC")->required();
  stage_cmd->add_option("-p,--param", s->parameters, "KEY=VALUE stage parameter (repeatable)");
  stage_cmd->add_option("--secure", s->secure,
                        "DDS Security for the dds:// endpoints with this identity folder (`explica dds keys init`)");
  on_run(stage_cmd, exit_code, [s] { return stage(*s); });

  auto* stages_cmd = app.add_subcommand("stages", "List the stage kinds with their inputs, output and parameters");
  on_run(stages_cmd, exit_code, [] { return list_stages(); });
});

}  // namespace
}  // namespace explica::cli
