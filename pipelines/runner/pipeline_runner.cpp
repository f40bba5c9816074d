// The pipeline runner (pipeline_runner.hpp): one planning decision per step shared by status,
// --dry-run and run; execution in dependency order with up to -j steps at once; the
// content-addressed cache, the run cache, the stat cache and the history log of
// pipelines/versioning/ around each step.
#include "pipelines/runner/pipeline_runner.hpp"

#include <fmt/core.h>
#include <sys/stat.h>

#include <chrono>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "formats/content_hash.hpp"
#include "formats/dataset_manifest.hpp"
#include "formats/file_glob.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_reader.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/versioning/file_hash.hpp"
#include "pipelines/versioning/folder_lock.hpp"
#include "pipelines/versioning/history_log.hpp"
#include "pipelines/versioning/object_store.hpp"
#include "pipelines/versioning/run_cache.hpp"
#include "pipelines/versioning/stat_cache.hpp"

namespace explica::pipelines {
namespace {

namespace fs = std::filesystem;
namespace vs = versioning;

struct ResolvedStep {
  const StepDefinition* step = nullptr;
  const StageKind* kind = nullptr;
  std::map<std::string, fs::path> inputs;
  std::vector<std::string> rerunning_inputs;  // upstream steps that (would) rerun first: content unknown
  std::vector<std::string> missing_inputs;    // inputs that do not exist and will not be made
  fs::path output;
  std::string run_id;         // empty when an input's content is unknown or missing
  nlohmann::json identity;    // what the run id hashes; also stamped into the output header
  nlohmann::json parameters;  // as given to the stage (file parameters resolved)
};

fs::path manifest_path(const PipelineDefinition& p) { return p.output_dir / "manifest.json"; }

std::string content_hash_of(const fs::path& file) {
  if (!fs::exists(file)) return {};
  return formats::RecordFileReader::read_header_and_footer(file).second.content_hash;
}

std::string safe_content_hash(const fs::path& file) {
  try {
    return content_hash_of(file);
  } catch (const formats::RecordFileError&) {
    return {};  // a damaged file counts as missing: its producer reruns
  }
}

// `known`: for each step planned so far, its output's content hash, or nullopt when it (would)
// rerun.  Steps not in `known` (not selected by --only) are taken as their outputs are.
ResolvedStep resolve(const PipelineDefinition& p, const StepDefinition& step,
                     const std::map<std::string, std::optional<std::string>>& known) {
  ResolvedStep r;
  r.step = &step;
  r.kind = find_stage_kind(step.stage);
  r.output = p.output_dir / step.output;
  nlohmann::json inputs = nlohmann::json::object();
  for (const auto& [role, source] : step.inputs) {
    const bool is_file = source.rfind("file:", 0) == 0;
    fs::path path = is_file ? p.source.parent_path() / source.substr(5) : p.output_dir / p.find(source)->output;
    r.inputs[role] = path;
    std::string hash;
    if (!is_file && known.count(source)) {
      const auto& k = known.at(source);
      if (!k) {
        r.rerunning_inputs.push_back(source);
        continue;
      }
      hash = *k;
    } else {
      hash = safe_content_hash(path);
    }
    if (hash.empty()) r.missing_inputs.push_back(is_file ? source : source);
    inputs[role] = hash;
  }
  // Parameters naming a file ("labels_file") are inputs too: their content joins the run id, and
  // the stage gets the path resolved against the pipeline's folder.
  r.parameters = step.parameters;
  nlohmann::json files = nlohmann::json::object();
  for (auto& [key, value] : r.parameters.items()) {
    if (key.size() < 5 || key.compare(key.size() - 5, 5, "_file") != 0 || !value.is_string()) continue;
    // An empty value is no file (`--set '*_labeled.tasks_file='` takes a template's file away).
    if (value.get<std::string>().empty()) continue;
    fs::path file = value.get<std::string>();
    if (file.is_relative()) file = p.source.parent_path() / file;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw cli::InputError("step " + step.id + ": " + key + " " + file.string() + " is not a file");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw cli::InputError("step " + step.id + ": cannot read " + key + " " + file.string());
    const std::string bytes{std::istreambuf_iterator<char>(in), {}};
    files[key] = formats::content_hash_hex(bytes);
    value = file.string();
  }
  // A glob parameter (ParameterSpec::file_glob: import_problems' `problems`) names a set of files:
  // the set enters the run id as [name, content hash] pairs sorted by name (the expansion's
  // order, formats/file_glob.hpp), each name relative to the pipeline file's folder.  Editing a
  // file changes its hash, adding, removing or renaming one changes the list: each reruns the
  // step and what depends on it, and nothing else (DVC's file dependencies, one per file).  The
  // stage gets the pattern resolved against the pipeline's folder and expands it the same way.
  const fs::path base = p.source.parent_path();
  for (auto& [key, value] : r.parameters.items()) {
    const ParameterSpec* spec = find_parameter(r.kind->parameters, key);
    if (!spec || !spec->file_glob || !value.is_string()) continue;
    fs::path pattern = value.get<std::string>();
    if (pattern.is_relative()) pattern = base / pattern;
    std::vector<fs::path> matched;
    try {
      matched = formats::expand_file_glob(pattern.string());
    } catch (const formats::FileGlobError& e) {
      throw cli::InputError("step " + step.id + ": " + key + ": " + e.what());
    }
    if (matched.empty())
      throw cli::InputError("step " + step.id + ": " + key + " '" + value.get<std::string>() + "' matches no file (in " +
                            (base.empty() ? std::string(".") : base.string()) + ")");
    nlohmann::json set = nlohmann::json::array();
    for (const auto& file : matched) {
      std::ifstream in(file, std::ios::binary);
      if (!in) throw cli::InputError("step " + step.id + ": cannot read " + key + " file " + file.string());
      const std::string bytes{std::istreambuf_iterator<char>(in), {}};
      const fs::path relative = file.lexically_relative(base);
      set.push_back({relative.empty() ? file.string() : relative.string(), formats::content_hash_hex(bytes)});
    }
    files[key] = std::move(set);
    value = pattern.string();
  }
  r.identity = step_identity(*r.kind, step.parameters, inputs, files);
  if (r.rerunning_inputs.empty() && r.missing_inputs.empty()) r.run_id = step_run_id(r.identity);
  return r;
}

std::string shown(const nlohmann::json& v) { return v.is_null() ? "(unset)" : shown_value(formats::Json(v)); }

// Why a step whose manifest entry has another run id is stale, from the two identities.
std::string explain_change(const formats::ManifestEntry& entry, const ResolvedStep& r) {
  std::vector<std::string> why;
  if (entry.stage_version != r.kind->version)
    why.push_back(fmt::format("stage {} version {} → {}", r.kind->name, entry.stage_version, r.kind->version));
  const auto old = entry.identity.empty() ? nlohmann::json() : nlohmann::json::parse(entry.identity, nullptr, false);
  if (old.is_object()) {
    const auto& was = old.contains("parameters") ? old["parameters"] : nlohmann::json::object();
    const auto& now = r.identity["parameters"];
    std::set<std::string> keys;
    for (const auto& [k, v] : was.items()) keys.insert(k);
    for (const auto& [k, v] : now.items()) keys.insert(k);
    for (const auto& k : keys) {
      const auto a = was.contains(k) ? was[k] : nlohmann::json();
      const auto b = now.contains(k) ? now[k] : nlohmann::json();
      if (a != b) why.push_back(fmt::format("parameter {} {} → {}", k, shown(a), shown(b)));
    }
    const auto& in_was = old.contains("inputs") ? old["inputs"] : nlohmann::json::object();
    for (const auto& [role, hash] : r.identity["inputs"].items())
      if (!in_was.contains(role) || in_was[role] != hash) {
        const std::string& source = r.step->inputs.at(role);
        why.push_back(source.rfind("file:", 0) == 0 ? "input " + source + " changed" : "input " + source + " changed");
      }
    const auto& f_was = old.contains("files") ? old["files"] : nlohmann::json::object();
    if (r.identity.contains("files"))
      for (const auto& [key, hash] : r.identity["files"].items())
        if (!f_was.contains(key) || f_was[key] != hash) {
          if (!hash.is_array() || !f_was.contains(key) || !f_was[key].is_array()) {
            why.push_back("file of " + key + " changed");
            continue;
          }
          // A file set: name the files changed, added and removed.
          std::map<std::string, nlohmann::json> was_files, now_files;
          for (const auto& f : f_was[key]) if (f.is_array() && f.size() == 2 && f[0].is_string()) was_files[f[0].get<std::string>()] = f[1];
          for (const auto& f : hash) now_files[f[0].get<std::string>()] = f[1];
          for (const auto& [name, h] : now_files) {
            const auto w = was_files.find(name);
            if (w == was_files.end()) why.push_back("file " + name + " of " + key + " added");
            else if (w->second != h) why.push_back("file " + name + " of " + key + " changed");
          }
          for (const auto& [name, h] : was_files)
            if (!now_files.count(name)) why.push_back("file " + name + " of " + key + " removed");
        }
  }
  if (why.empty()) return "parameters or inputs changed";
  std::string text;
  for (const auto& w : why) text += (text.empty() ? "" : ", ") + w;
  return text;
}

enum class Action { UpToDate, Restore, Run, Blocked };

struct Decision {
  Action action = Action::Run;
  StepState state = StepState::Missing;
  std::string reason;
  std::optional<vs::RunCacheEntry> cached;  // for Restore
  std::string output_hash;                  // file hash of the output now (UpToDate)
  // What a rerun will make, when known before it: an output missing or changed on disk under an
  // unchanged run id is remade with the manifest's content (runs are deterministic), so the
  // steps after it stay up to date and status does not list them.
  std::optional<std::string> expected_content;
  // An object written through in place together with its hard-linked output: removed before the
  // step reruns, so the rerun's put stores the right bytes under that name again.
  std::string damaged_object;
};

struct Context {
  Context(const PipelineDefinition& pipeline, const RunOptions& options)
      : p(pipeline),
        o(options),
        manifest(formats::DatasetManifest::load(manifest_path(pipeline))),
        stat(pipeline.output_dir / ".explica" / "stat-cache.json"),
        store(vs::cache_folder(pipeline.output_dir, options.cache)),
        runs(vs::cache_folder(pipeline.output_dir, options.cache)) {}
  const PipelineDefinition& p;
  const RunOptions& o;
  formats::DatasetManifest manifest;
  vs::StatCache stat;
  vs::ObjectStore store;
  vs::RunCache runs;
  std::mutex mutex;  // manifest, known, actions
  std::map<std::string, std::optional<std::string>> known;
  std::map<std::string, std::string> actions;  // step id -> ran / restored / up to date
  int jobs = 1;  // steps at once, as run_steps resolved -j
};

bool same_inode(const fs::path& a, const fs::path& b) {
  struct ::stat sa {}, sb {};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_ino == sb.st_ino && sa.st_dev == sb.st_dev;
}

// The one decision (see the header).  Needs ctx.mutex held for the manifest.
Decision plan_step(Context& ctx, const ResolvedStep& r) {
  Decision d;
  if (!r.missing_inputs.empty()) {
    d.action = Action::Blocked;
    d.state = StepState::Blocked;
    std::string names;
    for (const auto& n : r.missing_inputs) names += (names.empty() ? "" : ", ") + n;
    d.reason = "input " + names + " does not exist (run the steps before it)";
    return d;
  }
  if (!r.rerunning_inputs.empty()) {
    d.state = StepState::Stale;
    std::string names;
    for (const auto& n : r.rerunning_inputs) names += (names.empty() ? "" : ", ") + n;
    d.reason = "input " + names + " reruns";
    return d;
  }
  const auto it = ctx.manifest.steps.find(r.step->id);
  bool output_damaged_in_place = false;
  if (ctx.o.force) {
    d.state = StepState::Stale;
    d.reason = "--force";
    return d;  // --force reruns the stage, never restores
  }
  if (it == ctx.manifest.steps.end()) {
    d.state = StepState::Missing;
    d.reason = "never run";
  } else if (it->second.run_id != r.run_id) {
    d.state = StepState::Stale;
    d.reason = explain_change(it->second, r);
  } else {
    std::string h;
    try {
      h = ctx.stat.hash(r.output, ctx.o.verify);
    } catch (const std::system_error&) {
      h.clear();
    }
    bool intact = false;
    d.expected_content = it->second.content_hash;
    if (h.empty()) {
      d.state = StepState::Missing;
      d.reason = "output missing";
    } else if (it->second.file_hash.empty()) {
      // A manifest from before the cache: trust the end marker's content hash once, then the file hash.
      intact = safe_content_hash(r.output) == it->second.content_hash;
    } else {
      intact = h == it->second.file_hash;
    }
    if (intact) {
      d.action = Action::UpToDate;
      d.state = StepState::Fresh;
      d.reason = "up to date";
      d.output_hash = h;
      return d;
    }
    if (!h.empty()) {
      d.state = StepState::Changed;
      d.reason = "output changed on disk";
      output_damaged_in_place = !it->second.file_hash.empty() && ctx.store.contains(it->second.file_hash) &&
                                same_inode(r.output, ctx.store.object_path(it->second.file_hash));
      // What status (--verify reads every byte) says: an output that explica (or anything that
      // replaces files) rewrote is a new inode, its object is intact and the run restores it;
      // one written in place through its hard link took the object with it, and the step reruns.
      if (output_damaged_in_place) {
        d.damaged_object = it->second.file_hash;
        d.reason = "output changed on disk, written in place through its hard link to the cache: the cache object "
                   "changed with it (it is dropped and the step reruns)";
      } else if (!it->second.file_hash.empty() && ctx.store.contains(it->second.file_hash)) {
        d.reason = "output changed on disk (replaced; its cache object is intact)";
      }
    }
  }
  if (auto entry = ctx.runs.find(r.run_id, ctx.p.name, r.step->id); entry && ctx.store.contains(entry->file_hash)) {
    // Written in place through a hard link, the output and its object are one damaged inode.
    if (!(output_damaged_in_place && it != ctx.manifest.steps.end() && entry->file_hash == it->second.file_hash)) {
      d.action = Action::Restore;
      d.cached = std::move(entry);
    }
  }
  return d;
}

std::vector<std::string> selected_steps(const PipelineDefinition& p, const RunOptions& o) {
  std::vector<std::string> out;
  std::set<std::string> chosen(o.only.begin(), o.only.end());
  for (const auto& step : p.steps) {
    bool take = o.only.empty() || chosen.count(step.id);
    if (!take && o.downstream)
      for (const auto& [role, source] : step.inputs) take = take || chosen.count(source);
    if (take) {
      chosen.insert(step.id);
      out.push_back(step.id);
    }
  }
  return out;
}

formats::ManifestEntry manifest_entry(const PipelineDefinition& p, const ResolvedStep& r, const std::string& file_hash,
                                      const std::string& content_hash, std::uint64_t records, double seconds) {
  return formats::ManifestEntry{r.kind->name, r.kind->version, r.run_id, fs::relative(r.output, p.output_dir).string(),
                                content_hash, records, seconds, file_hash, r.identity.dump()};
}

// Each stage's `threads` when several steps run at once: at most cores / jobs each, so the run
// uses no more threads than there are cores (0 = one per core becomes that share).  threads is
// not identity, so this changes neither run ids nor bytes.
nlohmann::json shared_threads(const StageKind& kind, nlohmann::json parameters, int jobs) {
  if (jobs <= 1) return parameters;
  const ParameterSpec* spec = find_parameter(kind.parameters, "threads");
  if (!spec || spec->identity) return parameters;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::uint64_t share = std::max<std::uint64_t>(1, cores / static_cast<unsigned>(jobs));
  const auto given = parameters.contains("threads") && parameters["threads"].is_number_unsigned()
                         ? parameters["threads"].get<std::uint64_t>() : 0;
  if (given == 0 || given > share) parameters["threads"] = share;
  return parameters;
}

void save_manifest(Context& ctx) {
  ctx.manifest.pipeline = ctx.p.name;
  ctx.manifest.save(manifest_path(ctx.p));
}

// Runs the stage of a step; stores its output in the cache and the run cache.
void execute(Context& ctx, const ResolvedStep& r, StepExecutor& executor, const std::string& reason) {
  StageRun run{{}, Endpoint{Endpoint::Kind::File, r.output.string()},
               StageParameters(r.kind->name, shared_threads(*r.kind, r.parameters, ctx.jobs), r.kind->parameters), ""};
  for (const auto& [role, path] : r.inputs) run.inputs[role] = Endpoint{Endpoint::Kind::File, path.string()};
  nlohmann::json header = r.identity;
  header["pipeline"] = ctx.p.name;
  header["step"] = r.step->id;
  header["run_id"] = r.run_id;
  run.header_parameters = header.dump();
  fmt::print(stderr, "[{}] running stage {} -> {} ({})\n", r.step->id, r.kind->name, r.output.string(), reason);
  nlohmann::json previous;  // how the step's last run was executed, for the executor's estimates
  {
    std::lock_guard lock(ctx.mutex);
    if (const auto it = ctx.manifest.steps.find(r.step->id); it != ctx.manifest.steps.end() && !it->second.execution.empty())
      previous = nlohmann::json::parse(it->second.execution, nullptr, false);
  }
  const auto start = std::chrono::steady_clock::now();
  const nlohmann::json execution =
      executor.execute(*r.kind, run, StepExecution{ctx.p.name, r.step->id, r.run_id, r.step->slurm, previous});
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
  const std::string fh = vs::file_hash(r.output);
  ctx.store.put(r.output, fh);
  ctx.runs.put(vs::RunCacheEntry{r.run_id, ctx.p.name, r.step->id, r.kind->name, r.kind->version, fh,
                                 footer.content_hash, footer.record_count, r.identity.dump()});
  ctx.stat.record(r.output, fh);
  std::lock_guard lock(ctx.mutex);
  ctx.manifest.steps[r.step->id] = manifest_entry(ctx.p, r, fh, footer.content_hash, footer.record_count, seconds);
  if (execution.is_object()) ctx.manifest.steps[r.step->id].execution = execution.dump();
  save_manifest(ctx);
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// The version this run leaves: every step of the pipeline the manifest has.
int append_version(Context& ctx) {
  vs::HistoryLog log(ctx.p.output_dir, ctx.p.name);
  vs::Version v;
  v.time = now_utc();
  v.pipeline = ctx.p.name;
  for (const auto& step : ctx.p.steps) {
    const auto it = ctx.manifest.steps.find(step.id);
    if (it == ctx.manifest.steps.end()) continue;
    const auto& e = it->second;
    const auto identity = nlohmann::json::parse(e.identity.empty() ? "{}" : e.identity, nullptr, false);
    const auto action = ctx.actions.count(step.id) ? ctx.actions.at(step.id) : "not selected";
    v.steps[step.id] = vs::VersionStep{e.stage, e.stage_version, e.run_id, e.output, e.file_hash, e.content_hash,
                                       e.record_count, action,
                                       identity.is_object() && identity.contains("parameters") ? identity["parameters"]
                                                                                               : nlohmann::json::object()};
    // How it ran, for the version that ran it (up to date and restored steps did not run now).
    if (action == "ran" && !e.execution.empty()) v.steps[step.id].execution = nlohmann::json::parse(e.execution, nullptr, false);
  }
  const auto versions = log.read().versions;  // its torn-line warning was printed before the steps ran
  if (!versions.empty()) {
    for (const auto& [id, s] : v.steps) {
      const auto it = versions.back().steps.find(id);
      if (it == versions.back().steps.end()) continue;
      std::set<std::string> keys;
      for (const auto& [k, x] : it->second.parameters.items()) keys.insert(k);
      for (const auto& [k, x] : s.parameters.items()) keys.insert(k);
      for (const auto& k : keys) {
        const auto a = it->second.parameters.contains(k) ? it->second.parameters[k] : nlohmann::json();
        const auto b = s.parameters.contains(k) ? s.parameters[k] : nlohmann::json();
        if (a != b) v.changes.push_back(fmt::format("{}.{} {} → {}", id, k, shown(a), shown(b)));
      }
      if (it->second.stage_version != s.stage_version)
        v.changes.push_back(fmt::format("{}: stage {} version {} → {}", id, s.stage, it->second.stage_version, s.stage_version));
    }
  }
  return log.append(std::move(v));
}

// The cache remembers which output folders use it, so `gc` on a shared cache keeps what the
// other folders' histories need.
void register_root(const PipelineDefinition& p, const vs::ObjectStore& store) {
  std::error_code ec;
  const std::string folder = fs::absolute(p.output_dir, ec).lexically_normal().string();
  const fs::path file = store.root() / "roots" / formats::content_hash_hex(folder);
  if (fs::exists(file, ec)) return;
  fs::create_directories(file.parent_path());
  formats::replace_file(file, folder + "\n");
}

void sweep(const PipelineDefinition& p, const vs::ObjectStore& store) {
  for (const auto& file : remove_stale_temporaries(p.output_dir))
    fmt::print(stderr, "removed {}, left by an interrupted write\n", file.string());
  std::error_code ec;
  // report/: the reports replace their files by rename too (formats::replace_file), so a killed
  // run can leave a temporary there.
  for (const fs::path& dir : {p.output_dir / ".explica", vs::HistoryLog::folder(p.output_dir), store.root() / "roots",
                              p.output_dir / "report"})
    if (fs::is_directory(dir, ec)) formats::remove_stale_temporaries_in(dir);
  store.sweep_temporaries();
}

// The plan without running anything: status and --dry-run.
std::vector<std::pair<StepStatus, Action>> plan(Context& ctx) {
  std::vector<std::pair<StepStatus, Action>> out;
  std::lock_guard lock(ctx.mutex);
  for (const auto& id : selected_steps(ctx.p, ctx.o)) {
    const ResolvedStep r = resolve(ctx.p, *ctx.p.find(id), ctx.known);
    const Decision d = plan_step(ctx, r);
    StepStatus s{id, d.state, d.reason, r.run_id, d.action == Action::Restore};
    if (d.action == Action::UpToDate) ctx.known[id] = ctx.manifest.steps.at(id).content_hash;
    else if (d.action == Action::Restore) ctx.known[id] = d.cached->content_hash;
    else ctx.known[id] = d.expected_content;
    out.emplace_back(std::move(s), d.action);
  }
  return out;
}

// Plans and carries out one step during a run (its inputs are all done).
void run_step(Context& ctx, const std::string& id, StepExecutor& executor, RunSummary& summary) {
  ResolvedStep r;
  Decision d;
  formats::ManifestEntry e;  // the step's manifest entry when up to date (copied: other steps write the map)
  {
    std::lock_guard lock(ctx.mutex);
    r = resolve(ctx.p, *ctx.p.find(id), ctx.known);
    d = plan_step(ctx, r);
    if (d.action == Action::UpToDate) e = ctx.manifest.steps.at(id);
  }
  if (d.action == Action::Blocked) throw cli::InputError("step " + id + ": " + d.reason);
  if (d.action == Action::UpToDate) {
    fmt::print(stderr, "[{}] up to date\n", id);
    const std::string content_hash = e.content_hash;
    // Keep the cache whole: an output made before the cache existed (or with another --cache).
    if (!ctx.store.contains(d.output_hash)) ctx.store.put(r.output, d.output_hash);
    if (!ctx.runs.find(r.run_id, ctx.p.name, id)) {
      ctx.runs.put(vs::RunCacheEntry{r.run_id, ctx.p.name, id, r.kind->name, r.kind->version, d.output_hash,
                                     e.content_hash, e.record_count, r.identity.dump()});
    }
    std::lock_guard lock(ctx.mutex);
    if (ctx.manifest.steps.at(id).file_hash.empty()) {
      ctx.manifest.steps.at(id).file_hash = d.output_hash;
      ctx.manifest.steps.at(id).identity = r.identity.dump();
      save_manifest(ctx);
    }
    ctx.known[id] = content_hash;
    ctx.actions[id] = "up to date";
    ++summary.up_to_date;
    return;
  }
  if (d.action == Action::Restore && ctx.store.restore(d.cached->file_hash, r.output)) {
    fmt::print(stderr, "[{}] restored from cache ({})\n", id, d.reason);
    ctx.stat.record(r.output, d.cached->file_hash);
    std::lock_guard lock(ctx.mutex);
    ctx.manifest.steps[id] =
        manifest_entry(ctx.p, r, d.cached->file_hash, d.cached->content_hash, d.cached->record_count, 0);
    save_manifest(ctx);
    ctx.known[id] = d.cached->content_hash;
    ctx.actions[id] = "restored";
    ++summary.restored;
    return;
  }
  if (d.action == Action::Restore) d.reason += "; its cached output was damaged and is removed";
  if (!d.damaged_object.empty()) ctx.store.remove(d.damaged_object);
  execute(ctx, r, executor, d.reason);
  std::lock_guard lock(ctx.mutex);
  ctx.known[id] = ctx.manifest.steps.at(id).content_hash;
  ctx.actions[id] = "ran";
  ++summary.ran;
}

// Runs the selected steps, each once all its selected inputs are done, up to `jobs` at once;
// the lowest-numbered ready step first, so -j 1 runs them in the pipeline's order.
void run_steps(Context& ctx, const std::vector<std::string>& ids, StepExecutor& executor, RunSummary& summary) {
  const std::size_t n = ids.size();
  std::vector<std::vector<std::size_t>> deps(n);
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& [role, source] : ctx.p.find(ids[i])->inputs)
      for (std::size_t j = 0; j < i; ++j)
        if (ids[j] == source) deps[i].push_back(j);
  enum { Waiting, Running, Done };
  std::vector<int> state(n, Waiting);
  std::mutex m;
  std::condition_variable cv;
  std::exception_ptr failure;
  std::size_t running = 0;
  auto worker = [&] {
    std::unique_lock lock(m);
    for (;;) {
      std::optional<std::size_t> next;
      bool left = false;
      for (std::size_t i = 0; i < n && !next; ++i) {
        if (state[i] != Waiting) continue;
        left = true;
        bool ready = true;
        for (const auto j : deps[i]) ready = ready && state[j] == Done;
        if (ready) next = i;
      }
      if (failure || !left) return;
      if (!next) {
        cv.wait(lock);
        continue;
      }
      state[*next] = Running;
      ++running;
      lock.unlock();
      std::exception_ptr error;
      try {
        run_step(ctx, ids[*next], executor, summary);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      --running;
      state[*next] = Done;
      if (error && !failure) failure = error;
      cv.notify_all();
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t jobs = std::min<std::size_t>(n, ctx.o.jobs <= 0 ? cores : static_cast<std::size_t>(ctx.o.jobs));
  ctx.jobs = static_cast<int>(std::max<std::size_t>(1, jobs));
  if (jobs <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < jobs; ++k) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

nlohmann::json step_identity(const StageKind& kind, const nlohmann::json& parameters, const nlohmann::json& input_hashes,
                             const nlohmann::json& file_hashes) {
  nlohmann::json identity_parameters = nlohmann::json::object();
  for (const auto& [key, value] : parameters.items()) {
    const ParameterSpec* spec = find_parameter(kind.parameters, key);
    if (spec && !spec->identity) continue;
    identity_parameters[key] = spec ? nlohmann::json(identity_value(*spec, formats::Json(value))) : value;
  }
  nlohmann::json identity = {{"stage", kind.name}, {"stage_version", kind.version}, {"parameters", identity_parameters},
                             {"inputs", input_hashes}};
  if (!file_hashes.empty()) identity["files"] = file_hashes;
  return identity;
}

std::string step_run_id(const nlohmann::json& identity) { return formats::content_hash_hex(identity.dump()); }

std::vector<StepStatus> pipeline_status(const PipelineDefinition& p, const RunOptions& options) {
  Context ctx(p, options);
  std::vector<StepStatus> out;
  for (auto& [s, action] : plan(ctx)) out.push_back(std::move(s));
  std::error_code ec;
  if (fs::is_directory(p.output_dir, ec)) ctx.stat.save();
  return out;
}

RunSummary run_pipeline_summary(const PipelineDefinition& p, const RunOptions& options) {
  RunSummary summary;
  if (options.dry_run) {
    Context ctx(p, options);
    for (const auto& [s, action] : plan(ctx)) {
      if (action == Action::UpToDate) {
        fmt::print(stderr, "[{}] up to date\n", s.id);
        ++summary.up_to_date;
      } else if (action == Action::Restore) {
        fmt::print(stderr, "[{}] would be restored from cache: {}\n", s.id, s.reason);
        ++summary.restored;
      } else if (action == Action::Blocked) {
        fmt::print(stderr, "[{}] cannot run: {}\n", s.id, s.reason);
      } else {
        fmt::print(stderr, "[{}] would run: {}\n", s.id, s.reason);
        ++summary.ran;
      }
    }
    return summary;
  }
  // The runner makes its own output folder (nothing else creates folders), holds its lock while
  // it changes it, and clears the temporaries that interrupted writes left there.
  fs::create_directories(p.output_dir);
  std::optional<vs::FolderLock> lock;
  if (options.take_lock) lock.emplace(p.output_dir, options.wait, "explica run " + p.name);
  Context ctx(p, options);
  // Shared with other runs, exclusive of gc, until the history names every object this run
  // stored (folder_lock.hpp, CacheLock).
  const vs::CacheLock cache_lock(ctx.store.root(), vs::CacheLock::Mode::Shared, true, "explica run " + p.name);
  // The history is read before any step runs: a damaged line stops the run here (file:line,
  // exit 2) instead of after all its work; a torn last line is reported now and left out by
  // the append at the end (formats/json_lines.hpp).
  if (const auto history = vs::HistoryLog(p.output_dir, p.name).read(); !history.warning.empty())
    fmt::print(stderr, "warning: {}\n", history.warning);
  sweep(p, ctx.store);
  register_root(p, ctx.store);
  LocalStepExecutor local;
  StepExecutor& executor = options.executor ? *options.executor : local;
  try {
    run_steps(ctx, selected_steps(p, options), executor, summary);
  } catch (...) {
    ctx.stat.save();
    throw;
  }
  ctx.stat.save();
  summary.version = append_version(ctx);
  return summary;
}

void walk_run_ids(const PipelineDefinition& p, const RunOptions& options,
                  const std::function<std::string(const std::string&, const std::string&)>& fetch) {
  Context ctx(p, options);
  for (const auto& id : selected_steps(p, options)) {
    const ResolvedStep r = resolve(p, *p.find(id), ctx.known);
    if (r.run_id.empty()) {
      ctx.known[id] = std::nullopt;
      continue;
    }
    std::string h = fetch(id, r.run_id);
    const auto it = ctx.manifest.steps.find(id);
    if (h.empty() && it != ctx.manifest.steps.end() && it->second.run_id == r.run_id) h = it->second.content_hash;
    ctx.known[id] = h.empty() ? std::nullopt : std::optional<std::string>(h);
  }
}

int run_pipeline(const PipelineDefinition& p, const RunOptions& options) { return run_pipeline_summary(p, options).ran; }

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
  run.header_parameters = step_identity(*kind, parameters, input_hashes, nlohmann::json::object()).dump();
  kind->run(run);
}

}  // namespace explica::pipelines
