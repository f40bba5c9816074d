// explica log | diff | checkout | gc | push | pull | lineage: a pipeline's dataset versions, as
// DVC's exp/diff/checkout/gc/push/pull do them, over pipelines/versioning/.
#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "formats/dataset_manifest.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/reports/reports.hpp"
#include "pipelines/runner/pipeline_runner.hpp"
#include "pipelines/versioning/folder_lock.hpp"
#include "pipelines/versioning/garbage_collection.hpp"
#include "pipelines/versioning/history_log.hpp"
#include "pipelines/runner/lineage.hpp"
#include "pipelines/versioning/object_store.hpp"
#include "pipelines/versioning/remote.hpp"
#include "pipelines/versioning/run_cache.hpp"
#include "pipelines/versioning/stat_cache.hpp"

namespace explica::cli {
namespace {

namespace fs = std::filesystem;
namespace vs = pipelines::versioning;
using pipelines::PipelineDefinition;

struct VersionArguments {
  std::string pipeline;
  std::string output_dir;
  std::string cache;
  std::string remote;
  std::vector<std::string> overrides;
  std::vector<std::string> versions;
  std::string step;
  int keep = -1;
  bool dry_run = false;
  bool wait = false;
};

PipelineDefinition load(const VersionArguments& a, bool with_overrides = false) {
  PipelineDefinition p = pipelines::load_pipeline(pipelines::resolve_pipeline_path(a.pipeline));
  if (!a.output_dir.empty()) p.output_dir = a.output_dir;
  if (with_overrides) {
    for (const auto& o : a.overrides) pipelines::apply_override(p, o);
    pipelines::check_pipeline_parameters(p);
  }
  return p;
}

fs::path cache_of(const PipelineDefinition& p, const VersionArguments& a) { return vs::cache_folder(p.output_dir, a.cache); }

std::string short_hash(const std::string& h) { return h.size() > 12 ? h.substr(0, 12) : h; }

std::string human_bytes(std::uintmax_t n) {
  if (n < 10'000) return fmt::format("{} bytes", n);
  if (n < 10'000'000) return fmt::format("{:.1f} kB", n / 1e3);
  if (n < 10'000'000'000ull) return fmt::format("{:.1f} MB", n / 1e6);
  return fmt::format("{:.1f} GB", n / 1e9);
}

// How a step that ran was executed, as run --slurm records it (slurm_executor.hpp): one line.
std::string execution_line(const std::string& id, const nlohmann::json& e) {
  const auto list = [&](const char* key) {
    std::string out;
    if (e.contains(key) && e[key].is_array())
      for (const auto& v : e[key]) out += (out.empty() ? "" : ",") + (v.is_string() ? v.get<std::string>() : v.dump());
    return out.empty() ? std::string("?") : out;
  };
  const auto number = [&](const char* key) { return e.contains(key) && e[key].is_number() ? e[key].get<double>() : 0.0; };
  std::string line = fmt::format("{}: job(s) {} on {}; {:.0f} task(s), {:.0f} attempt(s); {:.1f} s", id, list("jobs"),
                                 list("nodes"), number("tasks"), number("attempts"), number("elapsed_seconds"));
  if (e.contains("mem") && e["mem"].is_string()) line += "; --mem " + e["mem"].get<std::string>();
  if (number("peak_memory_mb") > 0) line += fmt::format(", peak {:.0f} MB", number("peak_memory_mb"));
  if (e.contains("logs") && e["logs"].is_string()) line += "; logs " + e["logs"].get<std::string>();
  return line;
}

int log(const VersionArguments& a) {
  const PipelineDefinition p = load(a);
  const auto versions = vs::HistoryLog(p.output_dir, p.name).load();
  if (versions.empty()) {
    fmt::print("pipeline {} has no versions yet in {} (explica run makes them)\n", p.name, p.output_dir.string());
    return kExitOk;
  }
  for (auto it = versions.rbegin(); it != versions.rend(); ++it) {
    int ran = 0, restored = 0, fresh = 0;
    std::string ran_names, restored_names;
    for (const auto& [id, s] : it->steps) {
      if (s.action == "ran") ++ran, ran_names += (ran_names.empty() ? "" : ", ") + id;
      else if (s.action == "restored") ++restored, restored_names += (restored_names.empty() ? "" : ", ") + id;
      else ++fresh;
    }
    fmt::print("version {}  {}  {} ran, {} restored, {} up to date\n", it->number, it->time, ran, restored, fresh);
    if (!ran_names.empty()) fmt::print("    ran        {}\n", ran_names);
    if (!restored_names.empty()) fmt::print("    restored   {}\n", restored_names);
    for (const auto& c : it->changes) fmt::print("    changed    {}\n", c);
    for (const auto& [id, s] : it->steps)
      if (s.execution.is_object() && s.execution.value("executor", "") == "slurm")
        fmt::print("    slurm      {}\n", execution_line(id, s.execution));
    for (const auto& [id, s] : it->steps)
      fmt::print("    {:<24} {}  {} records\n", id, short_hash(s.file_hash), s.record_count);
  }
  return kExitOk;
}

struct ScoreMeans {
  double theta = 0, beta = 0;
  std::size_t n = 0;
};

std::optional<ScoreMeans> score_means(const vs::ObjectStore& store, const std::string& hash) {
  if (!store.contains(hash)) return std::nullopt;
  try {
    formats::RecordFileSource<formats::Score> source(store.object_path(hash));
    formats::Score s;
    ScoreMeans m;
    std::size_t nt = 0, nb = 0;
    while (source.next(s)) {
      ++m.n;
      if (std::isfinite(s.theta)) m.theta += s.theta, ++nt;
      if (std::isfinite(s.beta)) m.beta += s.beta, ++nb;
    }
    m.theta = nt ? m.theta / double(nt) : NAN;
    m.beta = nb ? m.beta / double(nb) : NAN;
    return m;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

int diff(const VersionArguments& a) {
  if (a.versions.size() > 2) throw InputError("diff takes at most two versions, got " + std::to_string(a.versions.size()));
  const PipelineDefinition p = load(a);
  const auto versions = vs::HistoryLog(p.output_dir, p.name).load();
  if (versions.size() < 2 && a.versions.size() < 2)
    if (versions.size() < 2 && a.versions.empty())
      throw InputError("pipeline " + p.name + " has " + std::to_string(versions.size()) +
                       " version(s); diff needs two (explica log " + p.name + ")");
  // Decision: no version compares the newest with the one before it; one compares it with the newest.
  const vs::Version& v1 = vs::find_version(versions, a.versions.empty() ? "-2" : a.versions[0], p.name);
  const vs::Version& v2 = vs::find_version(versions, a.versions.size() < 2 ? "-1" : a.versions[1], p.name);
  const vs::ObjectStore store(cache_of(p, a));
  fmt::print("version {} → version {}\n", v1.number, v2.number);
  std::set<std::string> ids;
  for (const auto& [id, s] : v1.steps) ids.insert(id);
  for (const auto& [id, s] : v2.steps) ids.insert(id);
  int differing = 0;
  for (const auto& step : p.steps) ids.insert(step.id);
  for (const auto& id : ids) {
    const auto i1 = v1.steps.find(id), i2 = v2.steps.find(id);
    if (i1 == v1.steps.end() && i2 == v2.steps.end()) continue;
    if (i1 == v1.steps.end() || i2 == v2.steps.end()) {
      fmt::print("{}: only in version {}\n", id, i1 == v1.steps.end() ? v2.number : v1.number);
      ++differing;
      continue;
    }
    const auto &s1 = i1->second, &s2 = i2->second;
    if (s1.file_hash == s2.file_hash && s1.run_id == s2.run_id) continue;
    ++differing;
    fmt::print("{}: output {} → {}", id, short_hash(s1.file_hash), short_hash(s2.file_hash));
    if (s1.record_count != s2.record_count) fmt::print(", records {} → {}", s1.record_count, s2.record_count);
    fmt::print("\n");
    std::set<std::string> keys;
    for (const auto& [k, x] : s1.parameters.items()) keys.insert(k);
    for (const auto& [k, x] : s2.parameters.items()) keys.insert(k);
    for (const auto& k : keys) {
      const auto x = s1.parameters.contains(k) ? s1.parameters[k].dump() : "(unset)";
      const auto y = s2.parameters.contains(k) ? s2.parameters[k].dump() : "(unset)";
      if (x != y) fmt::print("    parameter {} {} → {}\n", k, x, y);
    }
    if (s1.stage_version != s2.stage_version) fmt::print("    stage {} version {} → {}\n", s2.stage, s1.stage_version, s2.stage_version);
    if (s1.file_hash == s2.file_hash) fmt::print("    (same bytes: the run id changed, not the output)\n");
    if (s2.stage == "score") {
      const auto m1 = score_means(store, s1.file_hash), m2 = score_means(store, s2.file_hash);
      if (m1 && m2)
        fmt::print("    mean θ {:.4f} → {:.4f} ({:+.4f}), mean β {:.4f} → {:.4f} ({:+.4f})\n", m1->theta, m2->theta,
                   m2->theta - m1->theta, m1->beta, m2->beta, m2->beta - m1->beta);
      else
        fmt::print("    (mean θ and β: an output is no longer in the cache)\n");
    }
  }
  if (!differing) fmt::print("no differences\n");
  return kExitOk;
}

int checkout(const VersionArguments& a) {
  if (a.versions.size() != 1) throw InputError("checkout wants PIPELINE VERSION");
  const PipelineDefinition p = load(a);
  const auto versions = vs::HistoryLog(p.output_dir, p.name).load();
  const vs::Version& v = vs::find_version(versions, a.versions[0], p.name);
  vs::FolderLock lock(p.output_dir, a.wait, "explica checkout " + p.name);
  const vs::CacheLock cache_lock(cache_of(p, a), vs::CacheLock::Mode::Shared, true, "explica checkout " + p.name);
  vs::ObjectStore store(cache_of(p, a));
  const vs::RunCache runs(cache_of(p, a));
  // Every object first: a checkout either puts back the whole version or changes nothing.
  for (const auto& [id, s] : v.steps)
    if (!store.verify(s.file_hash))
      throw InputError(fmt::format("version {} of {}: output of step {} ({}) is not in the cache {} (removed by gc, "
                                   "or never pulled): nothing changed",
                                   v.number, p.name, id, short_hash(s.file_hash), store.root().string()));
  auto manifest = formats::DatasetManifest::load(p.output_dir / "manifest.json");
  manifest.pipeline = p.name;
  vs::StatCache stat(p.output_dir / ".explica" / "stat-cache.json");
  for (const auto& [id, s] : v.steps) {
    const fs::path output = p.output_dir / s.output;
    if (!store.restore(s.file_hash, output)) throw std::runtime_error("cannot restore " + output.string());
    stat.record(output, s.file_hash);
    const auto entry = runs.find(s.run_id, p.name, id);
    manifest.steps[id] = formats::ManifestEntry{s.stage, s.stage_version, s.run_id, s.output, s.content_hash,
                                                s.record_count, 0, s.file_hash,
                                                entry ? entry->identity : nlohmann::json{{"parameters", s.parameters}}.dump()};
    fmt::print(stderr, "[{}] checked out {}\n", id, short_hash(s.file_hash));
  }
  manifest.save(p.output_dir / "manifest.json");
  stat.save();
  bool complete = true;
  for (const auto& step : p.steps) complete = complete && v.steps.count(step.id);
  if (complete) write_reports(p);
  fmt::print(stderr, "pipeline {}: version {} checked out{} (explica status {} compares it with the definition now)\n",
             p.name, v.number, complete ? ", reports redone" : "", p.name);
  return kExitOk;
}

int gc(const VersionArguments& a) {
  const PipelineDefinition p = load(a);
  std::optional<vs::FolderLock> lock;
  if (!a.dry_run && fs::is_directory(p.output_dir)) lock.emplace(p.output_dir, a.wait, "explica gc " + p.name);
  const fs::path cache = cache_of(p, a);
  // Exclusive: no run of any folder sharing this cache stores an object while gc decides.
  std::optional<vs::CacheLock> cache_lock;
  if (!a.dry_run && fs::is_directory(cache))
    cache_lock.emplace(cache, vs::CacheLock::Mode::Exclusive, a.wait, "explica gc " + p.name);
  const auto r = vs::collect_garbage(cache, p.output_dir, p.name, a.keep, a.dry_run);
  fmt::print("{} {} objects ({} freed) and {} run-cache entries; kept {} objects ({}) in {}\n",
             a.dry_run ? "would remove" : "removed", r.objects_removed, human_bytes(r.bytes_freed), r.entries_removed,
             r.objects_kept, human_bytes(r.bytes_kept), cache.string());
  return kExitOk;
}

int push(const VersionArguments& a) {
  const PipelineDefinition p = load(a);
  vs::check_remote_folder(a.remote);
  const fs::path cache = cache_of(p, a);
  const vs::CacheLock cache_lock(cache, vs::CacheLock::Mode::Shared, true, "explica push " + p.name);
  const vs::ObjectStore store(cache);
  const vs::RunCache runs(cache);
  vs::ObjectStore remote_store(a.remote);
  const vs::RunCache remote_runs(a.remote);
  // What the pipeline's history and its current outputs name.
  std::set<std::string> keys;
  for (const auto& v : vs::HistoryLog(p.output_dir, p.name).load())
    for (const auto& [id, s] : v.steps) keys.insert(vs::RunCache::key(s.run_id, p.name, id));
  for (const auto& [id, e] : formats::DatasetManifest::load(p.output_dir / "manifest.json").steps)
    if (p.find(id)) keys.insert(vs::RunCache::key(e.run_id, p.name, id));
  vs::Transfer t;
  std::size_t skipped = 0;
  for (const auto& key : keys) {
    const auto entry = runs.load(key);
    if (!entry || !store.contains(entry->file_hash)) {
      ++skipped;
      continue;
    }
    vs::transfer_run(store, runs, remote_store, remote_runs, key, t);
  }
  fmt::print("pushed {} objects ({}) and {} run-cache entries to {}; {} objects were there already{}\n",
             t.objects_copied, human_bytes(t.bytes_copied), t.entries_copied, a.remote, t.objects_present,
             skipped ? fmt::format("; {} runs no longer in the cache were skipped", skipped) : std::string());
  return kExitOk;
}

int pull(const VersionArguments& a) {
  const PipelineDefinition p = load(a, true);
  vs::check_remote_folder(a.remote);
  const fs::path cache = cache_of(p, a);
  const vs::CacheLock cache_lock(cache, vs::CacheLock::Mode::Shared, true, "explica pull " + p.name);
  vs::ObjectStore store(cache);
  const vs::RunCache runs(cache);
  const vs::ObjectStore remote_store(a.remote);
  const vs::RunCache remote_runs(a.remote);
  vs::Transfer t;
  std::size_t missing = 0;
  pipelines::RunOptions o;
  o.cache = a.cache;
  pipelines::walk_run_ids(p, o, [&](const std::string& step, const std::string& run_id) -> std::string {
    const std::string key = vs::RunCache::key(run_id, p.name, step);
    auto local = runs.load(key);
    if (local && store.contains(local->file_hash)) return local->content_hash;
    const auto remote = remote_runs.load(key);
    if (!remote || !remote_store.contains(remote->file_hash)) {
      ++missing;
      return local ? local->content_hash : std::string();
    }
    vs::transfer_run(remote_store, remote_runs, store, runs, key, t);
    return remote->content_hash;
  });
  if (t.objects_copied || t.entries_copied) {
    std::error_code ec;
    fs::create_directories(p.output_dir, ec);
  }
  fmt::print("pulled {} objects ({}) and {} run-cache entries from {}; {} were here already; {} steps not in the "
             "remote (a run computes them)\n",
             t.objects_copied, human_bytes(t.bytes_copied), t.entries_copied, a.remote, t.objects_present, missing);
  return kExitOk;
}

int lineage(const VersionArguments& a) {
  const PipelineDefinition p = load(a);
  for (const auto& line : vs::lineage(p, a.step)) fmt::print("{}\n", line);
  return kExitOk;
}

const CommandRegistration registration(55, [](CLI::App& app, int& exit_code) {
  auto a = std::make_shared<VersionArguments>();
  auto common = [a](CLI::App* cmd) {
    cmd->add_option("PIPELINE", a->pipeline, "pipeline name or .toml path")->required();
    cmd->add_option("--out", a->output_dir, "output folder instead of the pipeline's output_dir");
  };
  auto cache_option = [a](CLI::App* cmd) {
    cmd->add_option("--cache", a->cache, "cache folder (default: $EXPLICA_CACHE, else OUT/.cache)");
  };

  auto* log_cmd = app.add_subcommand(
      "log", "List a pipeline's dataset versions, newest first: time, steps run/restored/up to date, parameter "
             "changes, each step's output hash and record count");
  common(log_cmd);
  on_run(log_cmd, exit_code, [a] { return log(*a); });

  auto* diff_cmd = app.add_subcommand(
      "diff", "Compare two versions (default: the newest with the one before; one VERSION: it with the newest): "
              "steps, parameters, output hashes and record counts that differ; for score outputs the change in "
              "mean θ and β");
  common(diff_cmd);
  diff_cmd->add_option("VERSION", a->versions, "version numbers from explica log (-1 = newest, -2 = the one before)")
      ->expected(0, 2);
  cache_option(diff_cmd);
  on_run(diff_cmd, exit_code, [a] { return diff(*a); });

  auto* checkout_cmd = app.add_subcommand(
      "checkout", "Put a version's outputs back from the cache (nothing reruns) and redo the reports; changes "
                  "nothing when an output is missing from the cache");
  common(checkout_cmd);
  checkout_cmd->add_option("VERSION", a->versions, "version number from explica log (-1 = newest)")->required()->expected(1);
  cache_option(checkout_cmd);
  checkout_cmd->add_flag("--wait", a->wait, "wait for a run holding the output folder instead of exiting 2");
  on_run(checkout_cmd, exit_code, [a] { return checkout(*a); });

  auto* gc_cmd = app.add_subcommand(
      "gc", "Remove from the cache the objects and run-cache entries no kept version needs, and print the bytes "
            "freed (kept: the current outputs, the newest N versions of PIPELINE, every version of every other "
            "pipeline and output folder using the cache)");
  common(gc_cmd);
  gc_cmd->add_option("--keep", a->keep, "keep only the newest N versions of PIPELINE (default: all)")
      ->check(pipelines::flag_check(pipelines::integer_parameter("keep", 0, 1'000'000, "all", "versions kept"), "--keep"));
  cache_option(gc_cmd);
  gc_cmd->add_flag("--dry-run", a->dry_run, "print what would be removed, remove nothing");
  gc_cmd->add_flag("--wait", a->wait, "wait for a run holding the output folder instead of exiting 2");
  on_run(gc_cmd, exit_code, [a] { return gc(*a); });

  auto* push_cmd = app.add_subcommand(
      "push", "Copy to a remote folder the cached outputs and run-cache entries of the pipeline's versions that "
              "the remote lacks (each verified by hash on arrival, written under a temporary name and renamed)");
  common(push_cmd);
  push_cmd->add_option("--remote", a->remote, "remote folder (NFS, a mounted bucket); must exist")->required();
  cache_option(push_cmd);
  on_run(push_cmd, exit_code, [a] { return push(*a); });

  auto* pull_cmd = app.add_subcommand(
      "pull", "Copy from a remote folder into the cache the outputs and run-cache entries a run of the pipeline "
              "(with these --set overrides) would use; afterwards explica run restores them instead of computing");
  common(pull_cmd);
  pull_cmd->add_option("--remote", a->remote, "remote folder that explica push filled; must exist")->required();
  pull_cmd->add_option("--set", a->overrides, "as for run: pull what the run with these overrides needs");
  cache_option(pull_cmd);
  on_run(pull_cmd, exit_code, [a] { return pull(*a); });

  auto* lineage_cmd = app.add_subcommand(
      "lineage", "Show what made a step's output, from the record files' headers: run id, stage and version, "
                 "input hashes, walked up to the committed inputs (files and parameters); flags an input whose "
                 "content no longer matches");
  common(lineage_cmd);
  lineage_cmd->add_option("STEP", a->step, "step id")->required();
  on_run(lineage_cmd, exit_code, [a] { return lineage(*a); });
});

}  // namespace
}  // namespace explica::cli
