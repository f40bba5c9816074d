// explica run | status | stage | stages: pipelines, dataset versioning, single stages.
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
#include <optional>

#include "pipelines/commands/command_registry.hpp"
#include "pipelines/runner/pipeline_runner.hpp"
#include "pipelines/runner/slurm_resources.hpp"
#include "pipelines/reports/reports.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/security/key_material.hpp"
#include "pipelines/security/secure_participant.hpp"
#include "pipelines/distributed/distributed_executor.hpp"
#include "pipelines/slurm/slurm_executor.hpp"
#include "pipelines/versioning/folder_lock.hpp"

namespace explica::cli {
namespace {

using namespace explica::pipelines;

struct RunArguments {
  std::vector<std::string> pipelines;
  std::vector<std::string> overrides;
  std::vector<std::string> only;
  std::string output_dir;
  std::string cache;
  bool force = false;
  bool dry_run = false;
  bool distributed = false;                    // --distributed: stale steps go to `explica worker`s
  std::string secure;                          // --secure: DDS Security identity of the coordinator
  explica::distributed::DistributedOptions distribution;
  bool slurm = false;                          // --slurm: stale steps submitted as Slurm jobs
  explica::slurm::SlurmOptions slurm_options;
  std::map<std::string, std::string> slurm_texts;  // --slurm-KEY of runner/slurm_resources.hpp's table, as given
  std::vector<std::string> slurm_extra;            // --slurm-extra, one sbatch argument each
  double slurm_poll_seconds = 0;
  bool jobs_given = false;
  std::string slurm_option_given;              // the first --slurm-* option given (an error without --slurm)
  bool downstream = false;
  bool wait = false;                           // --wait given: wait for the folder's lock
  std::string wait_text;                       // --wait SECONDS (empty: given alone, or not at all)
  bool verify = false;
  int jobs = 1;
};

RunOptions options_of(const RunArguments& a) {
  RunOptions o;
  o.force = a.force;
  o.only = a.only;
  o.dry_run = a.dry_run;
  o.downstream = a.downstream;
  o.jobs = a.jobs;
  o.wait = a.wait;
  o.cache = a.cache;
  o.verify = a.verify;
  return o;
}

void check_only(const std::vector<PipelineDefinition>& pipelines, const RunArguments& a) {
  for (const auto& id : a.only) {
    bool known = false;
    for (const auto& p : pipelines) known = known || p.find(id);
    if (!known) throw InputError("--only " + shown_value(nlohmann::json(id)) + ": no such step");
  }
  if (a.downstream && a.only.empty()) throw InputError("--downstream needs --only STEP");
}

PipelineDefinition load(const std::string& name, const RunArguments& a) {
  PipelineDefinition p = load_pipeline(resolve_pipeline_path(name));
  if (!a.output_dir.empty()) p.output_dir = a.output_dir;
  for (const auto& o : a.overrides) apply_override(p, o);
  check_pipeline_parameters(p);
  check_report_kinds(p);
  return p;
}

// The --slurm-KEY flags given, as a [steps.slurm] table the same checks pass.
SlurmResources slurm_resources_of(const RunArguments& a, const CLI::App& run_cmd) {
  nlohmann::json table = nlohmann::json::object();
  for (const auto& key : slurm_resource_keys()) {
    if (run_cmd.count(key.flag()) == 0) continue;
    const nlohmann::json value = key.form == SlurmResourceKey::Form::Arguments
                                     ? nlohmann::json(a.slurm_extra)
                                     : slurm_resource_value_from_text(key, a.slurm_texts.at(key.key));
    if (const auto why = slurm_resource_problem(key, value))
      throw InputError("option " + key.flag() + " = " + shown_value(value) + ": " + *why);
    table[key.key] = value;
  }
  return SlurmResources{}.overridden_by(table);
}

int run(const RunArguments& a) {
  // Every pipeline is loaded and checked (parameters, overrides, names) before any step runs.
  std::vector<PipelineDefinition> pipelines;
  for (const auto& name : a.pipelines) pipelines.push_back(load(name, a));
  check_only(pipelines, a);
  std::unique_ptr<explica::distributed::DistributedStepExecutor> distributed;
  if (!a.secure.empty() && !a.distributed) throw InputError("--secure needs --distributed (a local run uses no DDS)");
  if (!a.secure.empty() && !a.dry_run) {
    try {
      security::use_secure_identity(a.secure, "explica run --distributed", "coordinator");
    } catch (const security::SecurityError& e) {
      throw InputError(std::string("--secure: ") + e.what());
    }
  }
  if (a.slurm && a.distributed) throw InputError("--slurm and --distributed: choose one");
  if (!a.slurm && !a.slurm_option_given.empty()) throw InputError(a.slurm_option_given + " needs --slurm");
  if (a.distributed && !a.dry_run) distributed = std::make_unique<explica::distributed::DistributedStepExecutor>(a.distribution);
  std::unique_ptr<explica::slurm::SlurmStepExecutor> slurm;
  if (a.slurm && !a.dry_run) {
    explica::slurm::SlurmOptions so = a.slurm_options;
    so.shard_size = a.distribution.shard_size;
    slurm = std::make_unique<explica::slurm::SlurmStepExecutor>(so);
  }
  for (const auto& p : pipelines) {
    fmt::print(stderr, "pipeline {}: {} steps, output in {}\n", p.name, p.steps.size(), p.output_dir.string());
    RunOptions o = options_of(a);
    // --slurm: independent steps are submitted at once (the coordinator only waits on squeue).
    if (a.slurm && !a.jobs_given) o.jobs = 8;
    if (slurm) o.executor = slurm.get();
    else o.executor = distributed.get();
    // The folder stays locked through the reports: they read the outputs this run left.
    std::optional<versioning::FolderLock> lock;
    if (!a.dry_run) {
      std::filesystem::create_directories(p.output_dir);
      lock.emplace(p.output_dir, a.wait, "explica run " + p.name);
      o.take_lock = false;
    }
    RunSummary s;
    try {
      s = run_pipeline_summary(p, o);
    } catch (const explica::slurm::SlurmInterrupted& e) {
      fmt::print(stderr, "explica: {}\n", e.what());
      return 128 + SIGINT;
    }
    if (slurm && slurm->interrupted()) {
      fmt::print(stderr, "explica: interrupted; the steps that finished are kept\n");
      return 128 + SIGINT;
    }
    if (!a.dry_run && a.only.empty()) write_reports(p);
    if (a.dry_run)
      fmt::print(stderr, "pipeline {}: {} would run, {} would be restored from cache, {} up to date\n", p.name, s.ran,
                 s.restored, s.up_to_date);
    else
      fmt::print(stderr, "pipeline {}: {} of {} steps ran, {} restored from cache, {} up to date{}\n", p.name, s.ran,
                 p.steps.size(), s.restored, s.up_to_date,
                 s.version ? fmt::format("; version {} in explica log {}", s.version, p.name) : std::string());
  }
  return kExitOk;
}

int status(const RunArguments& a) {
  bool all_fresh = true;
  std::vector<PipelineDefinition> pipelines;
  for (const auto& name : a.pipelines) pipelines.push_back(load(name, a));
  check_only(pipelines, a);
  for (const auto& p : pipelines) {
    for (const auto& s : pipeline_status(p, options_of(a))) {
      const char* state = s.state == StepState::Fresh ? "fresh" : s.state == StepState::Stale ? "stale"
                        : s.state == StepState::Missing ? "missing" : s.state == StepState::Changed ? "changed"
                        : "blocked";
      fmt::print("{:<24} {:<8} {}{}\n", s.id, state, s.reason, s.restorable ? " (restorable from the cache)" : "");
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
             "since its output was made, or whose output changed on disk, and nothing else; a run the cache has "
             "seen is restored instead of recomputed; one run per output folder at a time");
  run_cmd->add_option("PIPELINE", a->pipelines, "pipeline name or .toml path")->required();
  run_cmd->add_option("--set", a->overrides, "override a parameter: STEP.PARAMETER=VALUE (repeatable; STEP may hold * to set every matching step)");
  run_cmd->add_option("--only", a->only, "run only these step ids (the other steps' outputs are used as they are)");
  run_cmd->add_flag("--downstream", a->downstream, "with --only: also every step that depends on them, transitively");
  run_cmd->add_option("--out", a->output_dir, "output folder instead of the pipeline's output_dir");
  run_cmd->add_option("--cache", a->cache,
                      "content-addressed cache folder (default: $EXPLICA_CACHE, else OUT/.cache); share one between "
                      "pipelines and users");
  run_cmd->add_option("-j,--jobs", a->jobs,
                      "run up to N independent steps at once (0 = one per core; default 1, with --slurm 8); each stage's "
                      "threads are capped at cores/N, and the outputs are the bytes -j 1 makes")
      ->check(flag_check(integer_parameter("jobs", 0, 256, "1", "steps at once"), "--jobs"));
  // One --wait for both things a run may wait for (issue 15's lock, issue 16's workers): given
  // alone it waits for the folder's lock as long as the other run takes; SECONDS also bounds
  // how long a distributed run goes on without any live worker.
  auto* wait_opt = run_cmd->add_option("--wait", a->wait_text,
                      "[SECONDS] wait instead of failing: for the output folder while another run holds it (as long "
                      "as that run takes), and with --distributed for a live worker, SECONDS at most (default 60)")
      ->expected(0, 1)
      ->check(flag_check(real_parameter("wait", 0, 1e7, "60", "seconds"), "--wait"));
  run_cmd->add_flag("--force", a->force, "rerun every step even when up to date (never restores from the cache)");
  run_cmd->add_flag("--dry-run", a->dry_run,
                    "print what the run would do for each step and why (run, restore from cache, up to date); "
                    "overrides are checked as the run checks them; runs nothing");
  // --distributed (pipelines/distributed/distributed_executor.hpp): the same runner, stale steps
  // handed to `explica worker` processes over DDS; outputs byte-identical to a local run's.
  run_cmd->add_flag("--distributed", a->distributed,
                    "hand the steps that run to `explica worker` processes over DDS (record-wise stages in shards, "
                    "whole-input ones to one worker); outputs are byte-identical to a local run's. Fails (exit 2, "
                    "finished steps kept) when no worker is alive for --wait seconds");
  run_cmd->add_option("--domain", a->distribution.domain_id, "with --distributed: DDS domain id, 0..230 (default 0)")
      ->check(flag_check(integer_parameter("domain", 0, dds::kMaxDomainId, "0", "DDS domain"), "--domain"));
  run_cmd->add_option("--min-workers", a->distribution.min_workers,
                      "with --distributed: workers to wait for before the first step (default 1)")
      ->check(flag_check(integer_parameter("min_workers", 1, 10000, "1", "workers"), "--min-workers"));
  // --slurm (pipelines/slurm/slurm_executor.hpp): the same runner, stale steps submitted as Slurm
  // job arrays; outputs byte-identical to a local run's.  Guide: docs/slurm.md.
  run_cmd->add_flag("--slurm", a->slurm,
                    "submit the steps that run as Slurm jobs (sbatch; record-wise stages as job arrays of "
                    "--shard-size records per task); the output folder must be on a file system every node sees; "
                    "outputs are byte-identical to a local run's. SIGINT/SIGTERM cancels every job it submitted "
                    "(exit 130); a failed job fails its step (exit 2) with the job id, Slurm's reason and its log");
  // The resources: one flag per key of the table [steps.slurm] reads too.
  std::vector<std::string> slurm_flags;
  for (const auto& key : slurm_resource_keys()) {
    CLI::Option* o = key.form == SlurmResourceKey::Form::Arguments
                         ? run_cmd->add_option(key.flag(), a->slurm_extra, key.help)
                         : run_cmd->add_option(key.flag(), a->slurm_texts[key.key], key.help);
    if (const ParameterSpec* spec = slurm_resource_number_spec(key))
      o->check(flag_check(*spec, key.flag()))->type_name(spec->type == ParameterSpec::Type::Integer ? "UINT" : "FLOAT");
    slurm_flags.push_back(key.flag());
  }
  run_cmd->add_option("--slurm-retries", a->slurm_options.retries,
                      "with --slurm: resubmit a failed job (array task) up to N times per run (default 0); a new run "
                      "starts every shard it submits at attempt 1")
      ->check(flag_check(integer_parameter("slurm-retries", 0, 100, "0", "resubmissions"), "--slurm-retries"));
  run_cmd->add_option("--slurm-poll", a->slurm_poll_seconds,
                      fmt::format("with --slurm: ask squeue about every job of the run at most every SECONDS (default "
                                  "{}; backing off to 6 times that while nothing changes)",
                                  explica::slurm::kDefaultPoll.count() / 1000))
      ->check(flag_check(real_parameter("slurm-poll", 0.05, 3600, "10", "seconds"), "--slurm-poll"));
  run_cmd->add_option("--slurm-max-jobs", a->slurm_options.max_jobs,
                      fmt::format("with --slurm: at most N tasks of the run in Slurm's queue at once, across steps, "
                                  "and each array's %N (default {}; 0: no limit of explica's)",
                                  explica::slurm::kDefaultMaxJobs))
      ->check(flag_check(integer_parameter("slurm-max-jobs", 0, 1'000'000, "1000", "queued tasks"), "--slurm-max-jobs"));
  run_cmd->add_flag("--slurm-keep-logs", a->slurm_options.keep_logs,
                    "with --slurm: keep every task's log after the step succeeded, in OUT/.explica/slurm-logs/STEP-RUNID/ "
                    "(shard-K.JOB_TASK.txt; the path is in the manifest and explica log)");
  for (const char* flag : {"--slurm-retries", "--slurm-poll", "--slurm-max-jobs", "--slurm-keep-logs"})
    slurm_flags.push_back(flag);
  run_cmd->add_option("--shard-size", a->distribution.shard_size,
                      "with --distributed or --slurm: input records per shard (worker shard or array task) of a "
                      "record-wise step (default 50)")
      ->check(flag_check(integer_parameter("shard_size", 1, std::uint64_t{1} << 32, "1", "records"), "--shard-size"));
  on_run(run_cmd, exit_code, [a, wait_opt, run_cmd, slurm_flags] {
    a->wait = wait_opt->count() > 0;
    a->jobs_given = run_cmd->count("--jobs") > 0;
    for (const auto& flag : slurm_flags)
      if (a->slurm_option_given.empty() && run_cmd->count(flag) > 0) a->slurm_option_given = flag;
    a->slurm_options.resources = slurm_resources_of(*a, *run_cmd);
    if (run_cmd->count("--slurm-poll") > 0)
      a->slurm_options.poll = std::chrono::milliseconds(static_cast<long>(std::lround(a->slurm_poll_seconds * 1000)));
    if (!a->wait_text.empty()) a->distribution.wait_seconds = std::stod(a->wait_text);  // checked above
    return run(*a);
  });
  run_cmd->add_option("--secure", a->secure,
                      "with --distributed: DDS Security with this coordinator identity folder (`explica dds keys "
                      "init DIR --hosts coordinator,worker1,...`): only workers of the same key folder get work");

  auto* status_cmd = app.add_subcommand(
      "status", "For each step: fresh, or what a run would do and why (stale: it or an input changed; missing; "
                "changed: its output differs on disk); exit 1 if any is not fresh");
  status_cmd->add_option("PIPELINE", a->pipelines, "pipeline name or .toml path")->required();
  status_cmd->add_option("--set", a->overrides, "as for run: the status of the run with these overrides");
  status_cmd->add_option("--out", a->output_dir, "as for run");
  status_cmd->add_option("--cache", a->cache, "as for run");
  status_cmd->add_option("--only", a->only, "as for run");
  status_cmd->add_flag("--downstream", a->downstream, "as for run");
  status_cmd->add_flag("--verify", a->verify,
                       "read every byte of every output and check its hash, instead of trusting the stat cache "
                       "(size, mtime, inode) for files that did not change");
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
