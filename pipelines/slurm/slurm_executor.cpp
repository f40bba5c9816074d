// Steps as Slurm job arrays (see slurm_executor.hpp).
#include "pipelines/slurm/slurm_executor.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <fstream>
#include <map>
#include <optional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "formats/record_file_reader.hpp"
#include "formats/record_file_writer.hpp"
#include "formats/output_files.hpp"
#include "pipelines/sharding/shard_files.hpp"
#include "pipelines/sharding/shard_plan.hpp"
#include "pipelines/slurm/slurm_client.hpp"
#include "pipelines/slurm/slurm_task.hpp"

namespace explica::slurm {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<int> g_signal{0};
void on_slurm_run_signal(int s) { g_signal.store(s); }

std::string shell_quoted(const std::string& s) {  // for /bin/sh, single quotes
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string last_lines(const fs::path& path, std::size_t n) {
  std::ifstream in(path);
  if (!in) return "(no log file " + path.string() + ")";
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (lines.size() > n) lines.erase(lines.begin());
  }
  std::string out;
  for (const auto& l : lines) out += "    " + l + "\n";
  return out.empty() ? "    (empty)\n" : out;
}

// A task "JOB_K" as squeue prints it.
std::string task_id(const std::string& job, std::size_t shard) { return fmt::format("{}_{}", job, shard); }

struct ShardState {
  std::string job;          // array job id of its current attempt; empty: not submitted
  unsigned attempts = 0;    // submissions so far
  bool done = false;
  std::string state;        // squeue's, for progress
};

}  // namespace

SlurmResources step_resources(const SlurmResources& run, const nlohmann::json& table) {
  SlurmResources r = run;  // the table's keys and types were checked when the pipeline was loaded
  if (!table.is_object()) return r;
  if (table.contains("cpus")) r.cpus = table.at("cpus").get<unsigned>();
  const std::pair<const char*, std::string*> fields[] = {
      {"partition", &r.partition}, {"account", &r.account}, {"time", &r.time}, {"mem", &r.mem}};
  for (const auto& [key, field] : fields)
    if (table.contains(key)) *field = table.at(key).get<std::string>();
  return r;
}

struct SlurmStepExecutor::Impl {
  SlurmOptions options;
  struct sigaction previous_int {}, previous_term {};
  std::mutex mutex;
  std::set<std::string> active_jobs;  // submitted or taken over, not known to be over

  explicit Impl(SlurmOptions o) : options(std::move(o)) {
    if (options.explica.empty()) {
      std::error_code ec;
      options.explica = fs::read_symlink("/proc/self/exe", ec).string();
      if (ec) options.explica = "explica";
    }
    g_signal.store(0);
    struct sigaction action {};
    action.sa_handler = on_slurm_run_signal;
    action.sa_flags = SA_RESTART;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, &previous_int);
    ::sigaction(SIGTERM, &action, &previous_term);
  }

  ~Impl() {
    cancel_all();
    ::sigaction(SIGINT, &previous_int, nullptr);
    ::sigaction(SIGTERM, &previous_term, nullptr);
  }

  void cancel_all() {
    std::vector<std::string> ids;
    {
      std::lock_guard lock(mutex);
      ids.assign(active_jobs.begin(), active_jobs.end());
      active_jobs.clear();
    }
    if (ids.empty()) return;
    cancel_jobs(ids);
    std::string list;
    for (const auto& id : ids) list += (list.empty() ? "" : " ") + id;
    fmt::print(stderr, "slurm: cancelled job(s) {}\n", list);
  }

  void check_signal(const std::string& step) {
    if (const int s = g_signal.load(); s != 0) {
      if (::isatty(2)) fmt::print(stderr, "\n");
      cancel_all();
      throw SlurmInterrupted(fmt::format("step {}: {}: every job of this run was cancelled (scancel); the shards that "
                                         "finished are kept, run again to resume",
                                         step, s == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)"));
    }
  }

  std::string submit(const fs::path& work, const SlurmResources& res, const pipelines::StepExecution& exec,
                     const std::vector<std::size_t>& shards) {
    std::string array;
    for (const auto k : shards) array += (array.empty() ? "" : ",") + std::to_string(k);
    std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=explica-" + exec.pipeline + "-" + exec.step_id,
                                     "--array=" + array, "--output=" + (work / "log-%a.%A.txt").string(),
                                     "--chdir=" + fs::current_path().string()};
    if (!res.partition.empty()) argv.push_back("--partition=" + res.partition);
    if (!res.account.empty()) argv.push_back("--account=" + res.account);
    if (!res.time.empty()) argv.push_back("--time=" + res.time);
    if (!res.mem.empty()) argv.push_back("--mem=" + res.mem);
    if (res.cpus > 0) argv.push_back("--cpus-per-task=" + std::to_string(res.cpus));
    argv.push_back((work / "job.sh").string());
    const ProgramResult r = run_program(argv);
    std::string job = r.out.substr(0, r.out.find_first_of(";\n"));
    if (r.status != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
      throw SlurmRunError(fmt::format("step {}: sbatch failed (exit {}): {}", exec.step_id, r.status,
                                      r.err.empty() ? r.out : r.err));
    std::lock_guard lock(mutex);
    active_jobs.insert(job);
    return job;
  }

  void execute(const pipelines::StageKind& kind, pipelines::StageRun& run, const pipelines::StepExecution& exec) {
    check_signal(exec.step_id);
    const SlurmResources res = step_resources(options.resources, exec.slurm);
    const sharding::ShardPlan plan = sharding::plan_step(kind, run);
    const bool cut = plan.placement == sharding::StepPlacement::RecordWise;
    const auto ranges = sharding::cut_step(kind, run, plan, options.shard_size);
    const fs::path output = fs::absolute(run.output.location);
    const fs::path work = output.parent_path() / ".explica" / "slurm" / (exec.step_id + "-" + exec.run_id.substr(0, 16));

    TaskSpec spec;
    spec.stage = kind.name;
    spec.header_parameters = run.header_parameters;
    for (const auto& [role, endpoint] : run.inputs) spec.inputs[role] = fs::absolute(endpoint.location).string();
    spec.sharded_role = cut ? plan.sharded_role : "";
    for (const auto& r : ranges) spec.shards.push_back({r.parameters, r.first, r.count});
    const std::string spec_text = to_json(spec).dump(1);
    // A work folder of another cut of the same run (another --shard-size) has nothing to reuse.
    std::error_code ec;
    if (fs::exists(work / "spec.json", ec) && sharding::read_file_bytes(work / "spec.json") != spec_text)
      fs::remove_all(work);
    fs::create_directories(work);
    formats::replace_file(work / "spec.json", spec_text);
    formats::replace_file(work / "job.sh",
                                    "#!/bin/sh\n# explica run --slurm: one shard of step " + exec.step_id + "\nexec " +
                                        shell_quoted(options.explica) + " slurm-task " + shell_quoted((work / "spec.json").string()) +
                                        "\n");
    fs::permissions(work / "job.sh", fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);

    const std::size_t n = spec.shards.size();
    std::vector<ShardState> shards(n);
    std::vector<std::uint64_t> shard_records(n);
    for (std::size_t k = 0; k < n; ++k)
      shard_records[k] = !cut ? 0 : plan.sharded_role.empty() ? spec.shards[k].parameters.value("count", std::uint64_t{0})
                                                              : spec.shards[k].count;

    // State of an earlier coordinator of this run (killed): its jobs and attempts.
    const fs::path state_path = work / "state.json";
    std::vector<std::string> jobs;
    if (fs::exists(state_path, ec)) {
      try {
        const auto state = nlohmann::json::parse(sharding::read_file_bytes(state_path));
        jobs = state.at("jobs").get<std::vector<std::string>>();
        const auto attempts = state.at("attempts").get<std::vector<unsigned>>();
        for (std::size_t k = 0; k < n && k < attempts.size(); ++k) shards[k].attempts = attempts[k];
      } catch (const std::exception&) {
        jobs.clear();
      }
    }
    auto save_state = [&] {
      std::vector<unsigned> attempts;
      for (const auto& s : shards) attempts.push_back(s.attempts);
      formats::replace_file(state_path, nlohmann::json{{"jobs", jobs}, {"attempts", attempts}}.dump());
    };
    std::size_t taken = 0, adopted = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (fs::exists(shard_file(work, k), ec)) {
        shards[k].done = true;
        ++taken;
      }
    if (!jobs.empty()) {
      const auto tasks = query_tasks(jobs);
      for (std::size_t k = 0; k < n; ++k) {
        if (shards[k].done) continue;
        for (const auto& job : jobs) {
          const auto it = tasks.find(task_id(job, k));
          if (it == tasks.end() || is_final_state(it->second.state)) continue;
          shards[k].job = job;
          std::lock_guard lock(mutex);
          active_jobs.insert(job);
          ++adopted;
        }
      }
    }
    if (taken || adopted)
      fmt::print(stderr, "[{}] slurm: resuming: {} shard(s) finished earlier are kept, {} still queued are followed\n",
                 exec.step_id, taken, adopted);

    const auto started = Clock::now();
    auto last_progress = started;
    std::string error;
    std::vector<std::string> mine;  // this step's job ids (for cancelling them on failure)
    auto submit_missing = [&] {
      std::vector<std::size_t> wanted;
      for (std::size_t k = 0; k < n; ++k)
        if (!shards[k].done && shards[k].job.empty()) wanted.push_back(k);
      if (wanted.empty()) return;
      const std::string job = submit(work, res, exec, wanted);
      jobs.push_back(job);
      mine.push_back(job);
      for (const auto k : wanted) {
        shards[k].job = job;
        shards[k].state = "PENDING";
        ++shards[k].attempts;
      }
      save_state();
      fmt::print(stderr, "[{}] slurm: job {} submitted: {} array task(s){}\n", exec.step_id, job, wanted.size(),
                 cut ? fmt::format(" of up to {} records each", options.shard_size) : std::string(" (one whole-input job)"));
    };
    for (const auto& s : shards)
      if (!s.job.empty() && std::find(mine.begin(), mine.end(), s.job) == mine.end()) mine.push_back(s.job);
    submit_missing();

    unsigned failed_attempts = 0;
    std::optional<Clock::time_point> squeue_failing_since;
    for (;;) {
      check_signal(exec.step_id);
      std::vector<std::string> live;
      for (const auto& s : shards)
        if (!s.done && !s.job.empty() && std::find(live.begin(), live.end(), s.job) == live.end()) live.push_back(s.job);
      if (live.empty()) break;
      // squeue may fail for a while (slurmctld busy or restarting): asked again at the next poll,
      // for up to a minute, before the step fails.
      std::map<std::string, TaskState> tasks;
      try {
        tasks = query_tasks(live);
        squeue_failing_since.reset();
      } catch (const std::runtime_error& e) {
        if (!squeue_failing_since) squeue_failing_since = Clock::now();
        if (Clock::now() - *squeue_failing_since > std::chrono::seconds(60)) {
          error = fmt::format("step {}: {} (for a minute)", exec.step_id, e.what());
          break;
        }
        std::this_thread::sleep_for(options.poll);
        continue;
      }
      for (std::size_t k = 0; k < n && error.empty(); ++k) {
        ShardState& s = shards[k];
        if (s.done || s.job.empty()) continue;
        const std::string id = task_id(s.job, k);
        const auto it = tasks.find(id);
        if (fs::exists(shard_file(work, k), ec) && (it == tasks.end() || is_final_state(it->second.state))) {
          s.done = true;
          s.state = "COMPLETED";
          continue;
        }
        if (it != tasks.end()) s.state = it->second.state;
        if (it != tasks.end() && !is_final_state(it->second.state)) continue;
        // Ended without its shard file: a failed attempt.
        const auto job = show_job(id);
        const auto field = [&](const char* key, const std::string& fallback) {
          const auto f = job.find(key);
          return f == job.end() ? fallback : f->second;
        };
        // Neither squeue nor scontrol knows it: cancelled while pending (Slurm drops such array
        // tasks at once), or purged after MinJobAge.
        const std::string state = field("JobState", it != tasks.end() ? it->second.state : "GONE");
        const std::string reason =
            field("Reason", it != tasks.end() ? it->second.reason
                                              : "no longer known to Slurm (cancelled while pending, or purged)");
        const fs::path log = work / fmt::format("log-{}.{}.txt", k, s.job);
        std::string log_text;
        {
          std::ifstream in(log);
          log_text.assign(std::istreambuf_iterator<char>(in), {});
        }
        std::string why = fmt::format("{}, reason {}, exit code {}", state, reason, field("ExitCode", "?"));
        if (log_text.find("exceeded memory limit") != std::string::npos || state == "OUT_OF_MEMORY")
          why = fmt::format("out of memory: it exceeded --slurm-mem {} ({})", res.mem.empty() ? "(default)" : res.mem, why);
        else if (state == "TIMEOUT")
          why = fmt::format("time limit {} reached ({})", res.time.empty() ? "(default)" : res.time, why);
        ++failed_attempts;
        if (s.attempts <= options.retries) {
          fmt::print(stderr, "[{}] slurm: job {} (shard {} of {}) failed: {}; resubmitting (attempt {} of {})\n",
                     exec.step_id, id, k, n, why, s.attempts + 1, options.retries + 1);
          s.job.clear();
          continue;
        }
        error = fmt::format("step {}: Slurm job {} (shard {} of {}, stage {}) failed after {} attempt(s): {}\n  log {}, "
                            "last lines:\n{}",
                            exec.step_id, id, k, n, kind.name, s.attempts, why, log.string(), last_lines(log, 8));
      }
      if (!error.empty()) break;
      submit_missing();
      const auto now = Clock::now();
      if (now - last_progress >= std::chrono::seconds(2)) {
        last_progress = now;
        print_progress(exec, shards, shard_records, failed_attempts, started);
      }
      std::this_thread::sleep_for(options.poll);
    }
    if (!error.empty()) {
      if (::isatty(2)) fmt::print(stderr, "\n");
      cancel_jobs(mine);
      forget(mine);
      throw SlurmRunError(error);
    }
    forget(mine);
    print_progress(exec, shards, shard_records, failed_attempts, started, true);
    write_output(exec, work, output, n, cut);
    fs::remove_all(work, ec);
  }

  void forget(const std::vector<std::string>& ids) {
    std::lock_guard lock(mutex);
    for (const auto& id : ids) active_jobs.erase(id);
  }

  void print_progress(const pipelines::StepExecution& exec, const std::vector<ShardState>& shards,
                      const std::vector<std::uint64_t>& records, unsigned failed, Clock::time_point started,
                      bool final = false) {
    std::size_t pending = 0, running = 0, done = 0;
    std::uint64_t records_done = 0;
    for (std::size_t k = 0; k < shards.size(); ++k) {
      if (shards[k].done) {
        ++done;
        records_done += records[k];
      } else if (shards[k].state == "RUNNING" || shards[k].state == "COMPLETING") {
        ++running;
      } else {
        ++pending;
      }
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
    const std::string line = fmt::format("[{}] slurm: {} job(s): {} pending, {} running, {} done, {} failed; {:.1f} records/s",
                                         exec.step_id, shards.size(), pending, running, done, failed,
                                         seconds > 0 ? double(records_done) / seconds : 0.0);
    // On a terminal the line updates in place (the step's last state ends it); in a log, as the
    // other runners print, one line every 2 s.
    if (::isatty(2)) fmt::print(stderr, "\r\033[K{}{}", line, final ? "\n" : "");
    else fmt::print(stderr, "{}\n", line);
  }

  // The coordinator's check of every shard and the step's output, as a local run writes it.
  void write_output(const pipelines::StepExecution& exec, const fs::path& work, const fs::path& output, std::size_t n,
                    bool cut) {
    const auto fail = [&](const std::string& what) {
      throw SlurmRunError(fmt::format("step {}: {}", exec.step_id, what));
    };
    if (!cut) {
      const fs::path file = shard_file(work, 0);
      formats::RecordFileReader reader(file);  // reads every record: framing, count and hashes checked
      std::string_view payload;
      while (reader.next(payload)) {
      }
      formats::install_file(output, [&](const fs::path& temporary) { fs::rename(file, temporary); });
      return;
    }
    std::optional<formats::RecordFileWriter> writer;
    std::string header;
    for (std::size_t k = 0; k < n; ++k) {
      formats::RecordFileReader reader(shard_file(work, k));
      const std::string h = sharding::header_to_json(reader.header());
      if (!writer) {
        header = h;
        writer.emplace(output, reader.header());
      } else if (h != header) {
        fail(fmt::format("shard {} carries another header than shard 0 (a task of another build or run?)", k));
      }
      std::string_view payload;
      while (reader.next(payload)) writer->append(payload);
    }
    writer->commit();
  }
};

SlurmStepExecutor::SlurmStepExecutor(SlurmOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
SlurmStepExecutor::~SlurmStepExecutor() = default;

void SlurmStepExecutor::execute(const pipelines::StageKind& kind, pipelines::StageRun& run,
                                const pipelines::StepExecution& step) {
  impl_->execute(kind, run, step);
}

bool SlurmStepExecutor::interrupted() const { return g_signal.load() != 0; }

}  // namespace explica::slurm
