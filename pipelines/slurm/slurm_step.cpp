// One step of a --slurm run on the cluster (see slurm_step.hpp).
#include "pipelines/slurm/slurm_step.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include "formats/output_files.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/record_file_writer.hpp"
#include "pipelines/sharding/shard_files.hpp"
#include "pipelines/sharding/shard_plan.hpp"

namespace explica::slurm {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string shell_quoted(const std::string& s) {  // for /bin/sh, single quotes
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string file_text(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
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

// "0-99,105,200-300" for sorted indices.
std::string array_ranges(const std::vector<std::size_t>& indices) {
  std::string out;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    out += (out.empty() ? "" : ",") +
           (j == i ? std::to_string(indices[i]) : fmt::format("{}-{}", indices[i], indices[j]));
    i = j + 1;
  }
  return out;
}

// The peak memory a task reported on its last line (slurm_task.cpp), in kB; 0 when none.
std::uint64_t reported_peak_kb(const std::string& log) {
  const auto at = log.rfind("peak memory ");
  if (at == std::string::npos) return 0;
  std::uint64_t kb = 0;
  for (std::size_t i = at + 12; i < log.size() && std::isdigit(static_cast<unsigned char>(log[i])) && kb < (1ull << 50); ++i)
    kb = kb * 10 + static_cast<std::uint64_t>(log[i] - '0');
  return kb;
}

bool is_running(const std::string& state) { return state == "RUNNING" || state == "COMPLETING"; }

// What progress shows for a task that waits: Slurm's reason (Priority, Resources, BeginTime,
// NodeDown, JobArrayTaskLimit, ...), the state when it is not plain PENDING (REQUEUED,
// NODE_FAIL, SUSPENDED, ...), and "requeued" once Slurm restarted it (node failure, requeue).
std::string waiting_label(const std::string& state, const std::string& reason, unsigned restarts) {
  std::string label = state.empty() || state == "PENDING" ? (reason == "None" ? "" : reason) : state;
  if (restarts > 0) label = "requeued" + (label.empty() ? "" : ": " + label);
  return label;
}

}  // namespace

SlurmStep::SlurmStep(const SlurmOptions& options, RunQueue& queue, const pipelines::StageKind& kind,
                     pipelines::StageRun& run, const pipelines::StepExecution& exec, std::function<void()> check_signal)
    : options_(options), queue_(queue), kind_(kind), run_(run), exec_(exec), check_signal_(std::move(check_signal)) {}

nlohmann::json SlurmStep::run() {
  check_signal_();
  prepare();
  take_over();
  started_ = Clock::now();
  try {
    submit_missing();
    std::uint64_t seen = 0;
    while (std::any_of(shards_.begin(), shards_.end(), [](const Shard& s) { return !s.done; })) {
      check_signal_();
      const QueuePoll poll = queue_.wait_for_poll(seen);
      check_signal_();
      if (!poll.error.empty() && poll.failing_for > std::chrono::seconds(60))
        fail(fmt::format("step {}: {} (for a minute)", exec_.step_id, poll.error));
      read_poll(poll);
      submit_missing();
      print_progress(false);
    }
  } catch (const SlurmInterrupted&) {
    throw;  // check_signal cancelled every job of the run
  } catch (...) {
    if (::isatty(2)) fmt::print(stderr, "\n");
    queue_.cancel(mine_);
    queue_.give_back_slots(queued_);
    throw;
  }
  queue_.forget(mine_);
  print_progress(true);
  write_output();
  return finish();
}

void SlurmStep::fail(const std::string& what) { throw SlurmRunError(what); }

void SlurmStep::prepare() {
  res_ = options_.resources.overridden_by(exec_.slurm);
  const sharding::ShardPlan plan = sharding::plan_step(kind_, run_);
  cut_ = plan.placement == sharding::StepPlacement::RecordWise;
  const auto ranges = sharding::cut_step(kind_, run_, plan, options_.shard_size);
  output_ = fs::absolute(run_.output.location);
  work_ = output_.parent_path() / ".explica" / "slurm" / (exec_.step_id + "-" + exec_.run_id.substr(0, 16));

  spec_.stage = kind_.name;
  spec_.header_parameters = run_.header_parameters;
  for (const auto& [role, endpoint] : run_.inputs) spec_.inputs[role] = fs::absolute(endpoint.location).string();
  spec_.sharded_role = cut_ ? plan.sharded_role : "";
  for (const auto& r : ranges) spec_.shards.push_back({r.parameters, r.first, r.count});
  const std::string spec_text = to_json(spec_).dump(1);
  // A work folder of another cut of the same run (another --shard-size) has nothing to reuse.
  std::error_code ec;
  if (fs::exists(work_ / "spec.json", ec) && sharding::read_file_bytes(work_ / "spec.json") != spec_text)
    fs::remove_all(work_);
  fs::create_directories(work_);
  formats::replace_file(work_ / "spec.json", spec_text);
  // $1: the shard of array task 0 (arrays are cut in blocks of MaxArraySize); the sum goes
  // through slurm-task's --shard check.
  formats::replace_file(
      work_ / "job.sh", "#!/bin/sh\n# explica run --slurm: one shard of step " + exec_.step_id + "; $1: the shard of array task 0\nexec " +
                            shell_quoted(options_.explica) + " slurm-task " + shell_quoted((work_ / "spec.json").string()) +
                            " --shard \"$(( $1 + ${SLURM_ARRAY_TASK_ID:?not a Slurm array task} ))\"\n",
      0744);

  shards_.assign(spec_.shards.size(), Shard{});
  for (std::size_t k = 0; k < shards_.size(); ++k)
    shards_[k].records = !cut_ ? 0 : plan.sharded_role.empty() ? spec_.shards[k].parameters.value("count", std::uint64_t{0})
                                                              : spec_.shards[k].count;
  default_mem_ = default_mem_mb();
}

std::optional<std::uint64_t> SlurmStep::default_mem_mb() const {
  if (res_.has("mem")) return std::nullopt;
  const auto in_64 = [](double mb) { return static_cast<std::uint64_t>(std::ceil(mb / 64.0)) * 64; };
  if (exec_.previous.is_object() && exec_.previous.value("peak_memory_mb", 0.0) > 0)
    return std::max<std::uint64_t>(256, in_64(exec_.previous.value("peak_memory_mb", 0.0) * 1.5 + 64));
  double bytes = 0;  // the input a task reads: its share of the sharded input, other inputs whole
  std::uint64_t most = 0;
  for (const auto& s : spec_.shards) most = std::max(most, s.count);
  for (const auto& [role, path] : spec_.inputs) {
    std::error_code ec;
    const double size = double(fs::file_size(path, ec));
    if (ec) continue;
    if (role == spec_.sharded_role) {
      const auto total = formats::RecordFileReader::read_header_and_footer(path).second.record_count;
      bytes += total > 0 ? size * double(std::min(most, total)) / double(total) : 0.0;
    } else {
      bytes += size;
    }
  }
  return in_64(256 + 4 * bytes / (1 << 20));
}

void SlurmStep::take_over() {
  std::error_code ec;
  std::size_t taken = 0, adopted = 0;
  for (std::size_t k = 0; k < shards_.size(); ++k)
    if (fs::exists(shard_file(work_, k), ec)) {
      shards_[k].done = true;
      ++taken;
    }
  // Jobs of earlier coordinators of this run id (a plain id: a state.json of before arrays were cut).
  if (fs::exists(work_ / "state.json", ec)) {
    try {
      const auto state = nlohmann::json::parse(sharding::read_file_bytes(work_ / "state.json"));
      for (const auto& j : state.at("jobs"))
        jobs_.push_back(j.is_string() ? Job{j.get<std::string>(), 0}
                                      : Job{j.at("id").get<std::string>(), j.at("offset").get<std::size_t>()});
    } catch (const std::exception&) {
      jobs_.clear();
    }
  }
  const std::set<std::string> cancelled = cancelled_jobs(work_);
  std::vector<std::string> followable;
  for (const auto& j : jobs_)
    if (!cancelled.count(j.id)) followable.push_back(j.id);
  if (!followable.empty()) {
    const auto tasks = query_tasks(followable);
    for (std::size_t k = 0; k < shards_.size(); ++k) {
      for (const auto& j : jobs_) {
        if (shards_[k].done || !shards_[k].job.empty() || cancelled.count(j.id) || k < j.offset) continue;
        const auto it = tasks.find(j.id + "_" + std::to_string(k - j.offset));
        if (it == tasks.end() || is_final_state(it->second.state)) continue;
        Shard& s = shards_[k];
        s.job = j.id;
        s.index = k - j.offset;
        s.attempts = 1;  // a new run's budget: the task it follows is its first attempt
        s.adopted = true;
        s.state = it->second.state;
        ++adopted;
        if (std::find(mine_.begin(), mine_.end(), j.id) == mine_.end()) {
          mine_.push_back(j.id);
          queue_.watch(j.id, work_);
        }
      }
    }
  }
  queue_.force_slots(adopted);
  queued_ += adopted;
  if (taken || adopted)
    fmt::print(stderr, "[{}] slurm: resuming: {} shard(s) finished earlier are kept, {} still queued are followed\n",
               exec_.step_id, taken, adopted);
}

void SlurmStep::save_state() {
  nlohmann::json jobs = nlohmann::json::array();
  for (const auto& j : jobs_) jobs.push_back({{"id", j.id}, {"offset", j.offset}});
  std::vector<unsigned> attempts;
  for (const auto& s : shards_) attempts.push_back(s.attempts);
  formats::replace_file(work_ / "state.json", nlohmann::json{{"jobs", jobs}, {"attempts", attempts}}.dump());
}

void SlurmStep::submit_missing() {
  std::vector<std::size_t> wanted;
  for (std::size_t k = 0; k < shards_.size(); ++k)
    if (!shards_[k].done && shards_[k].job.empty()) wanted.push_back(k);
  if (wanted.empty()) return;
  wanted.resize(queue_.take_slots(wanted.size()));  // the lowest shards first
  queued_ += wanted.size();
  // One array per attempt number (its own mem and time) and per block of MaxArraySize shards.
  const std::size_t block = std::max<std::size_t>(1, queue_.max_array_size());
  std::map<std::pair<unsigned, std::size_t>, std::vector<std::size_t>> arrays;
  for (const auto k : wanted) arrays[{shards_[k].attempts + 1, k / block}].push_back(k);
  for (const auto& [key, list] : arrays) submit(list, key.first, key.second * block);
}

void SlurmStep::submit(const std::vector<std::size_t>& shards, unsigned attempt, std::size_t offset) {
  std::vector<std::size_t> indices;
  for (const auto k : shards) indices.push_back(k - offset);
  const std::string array = array_ranges(indices) + (options_.max_jobs > 0 ? fmt::format("%{}", options_.max_jobs) : "");
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=explica-" + exec_.pipeline + "-" + exec_.step_id,
                                   "--array=" + array, "--output=" + (work_ / "log-%A_%a.txt").string(),
                                   "--chdir=" + fs::current_path().string()};
  for (const auto& key : pipelines::slurm_resource_keys())
    if (!key.sbatch.empty() && res_.has(key.key)) argv.push_back(key.sbatch + "=" + res_.text(key.key));
  if (res_.count("cpus") > 0) argv.push_back("--cpus-per-task=" + std::to_string(res_.count("cpus")));
  const auto time = res_.time_for_attempt(attempt);
  if (time) argv.push_back("--time=" + *time);
  const auto mem = res_.mem_for_attempt(attempt, default_mem_);
  if (mem) argv.push_back("--mem=" + *mem);
  for (const auto& extra : res_.arguments()) argv.push_back(extra);
  argv.push_back((work_ / "job.sh").string());
  argv.push_back(std::to_string(offset));
  const ProgramResult r = run_program(argv);
  std::string job = r.out.substr(0, r.out.find_first_of(";\n"));
  if (r.status != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos) {
    const std::size_t unused = std::min(queued_, shards.size());
    queue_.give_back_slots(unused);
    queued_ -= unused;
    fail(fmt::format("step {}: sbatch failed (exit {}): {}{}", exec_.step_id, r.status, r.err.empty() ? r.out : r.err,
                     default_mem_ && mem ? fmt::format("  (--mem {} was explica's estimate for this step: set --slurm-mem "
                                                       "or [steps.slurm] mem)", *mem)
                                         : std::string()));
  }
  queue_.watch(job, work_);
  jobs_.push_back({job, offset});
  mine_.push_back(job);
  for (const auto k : shards) {
    Shard& s = shards_[k];
    s.job = job;
    s.index = k - offset;
    s.state = "PENDING";
    s.reason.clear();
    s.restarts = 0;
    s.adopted = false;
    s.mem = mem.value_or("");
    s.time = time.value_or("");
    ++s.attempts;
  }
  save_state();  // before anything is said: a coordinator killed from here on is followed by the next
  fmt::print(stderr, "[{}] slurm: job {} submitted: {} array task(s){}{}{}\n", exec_.step_id, job, shards.size(),
             cut_ ? fmt::format(" of up to {} records each", options_.shard_size) : std::string(" (one whole-input job)"),
             offset > 0 ? fmt::format(", shards {} + index", offset) : std::string(),
             fmt::format(" (attempt {}{}{})", attempt, mem ? ", --mem " + *mem : "", time ? ", --time " + *time : ""));
}

void SlurmStep::read_poll(const QueuePoll& poll) {
  std::error_code ec;
  for (std::size_t k = 0; k < shards_.size(); ++k) {
    Shard& s = shards_[k];
    if (s.done || s.job.empty() || !poll.jobs.count(s.job)) continue;
    const auto it = poll.tasks.find(task_id(k));
    const bool listed = it != poll.tasks.end();
    if (listed) {
      s.state = it->second.state;
      s.reason = it->second.reason;
      s.restarts = it->second.restarts;
      if (!it->second.node.empty() && (is_running(s.state) || s.state == "COMPLETED")) nodes_.insert(it->second.node);
      if (!is_final_state(s.state)) continue;
    }
    if (fs::exists(shard_file(work_, k), ec)) {
      s.done = true;
      s.state = "COMPLETED";
      queue_.give_back_slots(1);
      --queued_;
      peak_kb_ = std::max(peak_kb_, reported_peak_kb(file_text(log_of(k))));
      continue;
    }
    task_ended(k, listed ? &it->second : nullptr);
  }
}

fs::path SlurmStep::log_of(std::size_t k) const { return work_ / fmt::format("log-{}.txt", task_id(k)); }

void SlurmStep::task_ended(std::size_t k, const TaskState* listed) {
  Shard& s = shards_[k];
  const std::string id = task_id(k);
  std::string state, reason, exit_code;
  if (listed) {
    state = listed->state, reason = listed->reason, exit_code = listed->exit_code;
  } else {  // left the queue: scontrol may still know it; neither does for a task cancelled while
            // pending (Slurm drops such array tasks at once) or purged after MinJobAge
    const auto job = show_job(id);
    const auto field = [&](const char* key, const std::string& fallback) {
      const auto f = job.find(key);
      return f == job.end() ? fallback : f->second;
    };
    state = field("JobState", "GONE");
    reason = field("Reason", "no longer known to Slurm (cancelled while pending, or purged)");
    exit_code = field("ExitCode", "");
  }
  queue_.give_back_slots(1);
  --queued_;
  if (s.adopted && (state == "CANCELLED" || state == "GONE")) {
    // Cancelled by the run that submitted it (or by hand, between the runs): not this run's failure.
    fmt::print(stderr, "[{}] slurm: job {} (shard {} of {}), queued by an earlier run, ended {}: resubmitted (not "
               "counted as a failure)\n", exec_.step_id, id, k, shards_.size(), state);
    s = Shard{.records = s.records};
    return;
  }
  const fs::path log = log_of(k);
  std::string why = fmt::format("{}, reason {}, exit code {}", state, reason, exit_code.empty() ? "?" : exit_code);
  if (file_text(log).find("exceeded memory limit") != std::string::npos || state == "OUT_OF_MEMORY")
    why = fmt::format("out of memory: it exceeded --slurm-mem {} ({})", s.mem.empty() ? "(default)" : s.mem, why);
  else if (state == "TIMEOUT")
    why = fmt::format("time limit {} reached ({})", s.time.empty() ? "(default)" : s.time, why);
  ++failed_attempts_;
  if (s.attempts <= options_.retries) {
    const auto mem = res_.mem_for_attempt(s.attempts + 1, default_mem_);
    const auto time = res_.time_for_attempt(s.attempts + 1);
    fmt::print(stderr, "[{}] slurm: job {} (shard {} of {}) failed: {}; resubmitting (attempt {} of {}{}{})\n",
               exec_.step_id, id, k, shards_.size(), why, s.attempts + 1, options_.retries + 1,
               mem && *mem != s.mem ? ", --mem " + *mem : "", time && *time != s.time ? ", --time " + *time : "");
    s.job.clear();
    return;
  }
  fail(fmt::format("step {}: Slurm job {} (shard {} of {}, stage {}) failed after {} attempt(s): {}\n  log {}, "
                   "last lines:\n{}",
                   exec_.step_id, id, k, shards_.size(), kind_.name, s.attempts, why, log.string(), last_lines(log, 8)));
}

void SlurmStep::print_progress(bool final) {
  std::size_t pending = 0, running = 0, done = 0;
  std::uint64_t records_done = 0;
  std::map<std::string, std::size_t> waiting;  // label -> tasks
  for (const auto& s : shards_) {
    if (s.done) {
      ++done;
      records_done += s.records;
    } else if (is_running(s.state)) {
      ++running;
    } else {
      ++pending;
      const auto label = s.job.empty() ? std::string("held by --slurm-max-jobs") : waiting_label(s.state, s.reason, s.restarts);
      if (!label.empty()) ++waiting[label];
    }
  }
  std::string reasons;
  for (const auto& [label, count] : waiting) reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", label, count);
  const std::string counts = fmt::format("[{}] slurm: {} job(s): {} pending{}, {} running, {} done, {} failed", exec_.step_id,
                                         shards_.size(), pending, reasons.empty() ? "" : " (" + reasons + ")", running,
                                         done, failed_attempts_);
  // A line when something changed (polls come every --slurm-poll seconds at most); on a
  // terminal it updates in place and the step's last state ends it.
  if (counts == last_progress_ && !(final && ::isatty(2))) return;
  last_progress_ = counts;
  const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  const std::string line = fmt::format("{}; {:.1f} records/s", counts, seconds > 0 ? double(records_done) / seconds : 0.0);
  if (::isatty(2)) fmt::print(stderr, "\r\033[K{}{}", line, final ? "\n" : "");
  else fmt::print(stderr, "{}\n", line);
}

// The coordinator's check of every shard and the step's output, as a local run writes it.
void SlurmStep::write_output() {
  if (!cut_) {
    const fs::path file = shard_file(work_, 0);
    formats::RecordFileReader reader(file);  // reads every record: framing, count and hashes checked
    std::string_view payload;
    while (reader.next(payload)) {
    }
    formats::install_file(output_, [&](const fs::path& temporary) { fs::rename(file, temporary); });
    return;
  }
  std::optional<formats::RecordFileWriter> writer;
  std::string header;
  for (std::size_t k = 0; k < shards_.size(); ++k) {
    formats::RecordFileReader reader(shard_file(work_, k));
    const std::string h = sharding::header_to_json(reader.header());
    if (!writer) {
      header = h;
      writer.emplace(output_, reader.header());
    } else if (h != header) {
      fail(fmt::format("step {}: shard {} carries another header than shard 0 (a task of another build or run?)",
                       exec_.step_id, k));
    }
    std::string_view payload;
    while (reader.next(payload)) writer->append(payload);
  }
  writer->commit();
}

nlohmann::json SlurmStep::finish() {
  std::error_code ec;
  nlohmann::json record = {{"executor", "slurm"},
                           {"jobs", mine_},
                           {"nodes", std::vector<std::string>(nodes_.begin(), nodes_.end())},
                           {"tasks", shards_.size()},
                           {"elapsed_seconds", std::round(std::chrono::duration<double>(Clock::now() - started_).count() * 10) / 10}};
  unsigned attempts = 0;
  for (const auto& s : shards_) attempts += s.attempts;
  record["attempts"] = attempts;
  record["failed_attempts"] = failed_attempts_;
  if (const auto mem = res_.mem_for_attempt(1, default_mem_)) record["mem"] = *mem;
  if (peak_kb_ > 0) record["peak_memory_mb"] = (peak_kb_ + 1023) / 1024;
  if (options_.keep_logs) {
    // Renamed by shard: shard-K.JOB_TASK.txt (a retried shard has one log per attempt).
    const fs::path logs = output_.parent_path() / ".explica" / "slurm-logs" / work_.filename();
    fs::remove_all(logs, ec);
    fs::create_directories(logs);
    std::map<std::string, std::size_t> offsets;
    for (const auto& j : jobs_) offsets[j.id] = j.offset;
    for (const auto& entry : fs::directory_iterator(work_)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("log-", 0) != 0 || name.size() < 9 || name.substr(name.size() - 4) != ".txt") continue;
      const std::string task = name.substr(4, name.size() - 8);  // JOB_INDEX
      const auto bar = task.find('_');
      const auto it = offsets.find(task.substr(0, bar));
      std::string shard = "?";
      if (bar != std::string::npos && it != offsets.end() && task.find_first_not_of("0123456789", bar + 1) == std::string::npos)
        shard = std::to_string(it->second + std::stoull(task.substr(bar + 1)));
      fs::rename(entry.path(), logs / fmt::format("shard-{}.{}.txt", shard, task));
    }
    record["logs"] = fs::relative(logs, output_.parent_path()).string();
  }
  fs::remove_all(work_, ec);
  return record;
}

}  // namespace explica::slurm
