// explica on a real Slurm (issue 25): a two-node cluster started once for this test binary by
// tests/pipelines/slurm_cluster.sh (munged, slurmctld, one slurmd per network namespace, veth
// pairs into a bridge; only addresses it made), stopped — daemons, namespaces, veths, bridge —
// when the binary ends, also after a failed assertion (the environment's TearDown, and atexit
// for an exit from inside a test); a binary killed outright has its cluster removed by the next.  Where the cluster cannot start (not root, packages missing)
// the binary prints why and exits 77, which ctest reports as skipped.
//
// The pipeline is the quickstart with fewer problems (--set), so a run takes a few seconds; the
// runs poll every 0.3 s (--slurm-poll; the default, 10 s, is for real clusters):
//   - quickstart --slurm equals a local run: every content_hash of manifest.json; one squeue per
//     poll for the whole run and no scontrol for jobs still listed; --slurm-keep-logs, and each
//     step's jobs, nodes and attempts in the manifest and `explica log`;
//   - one array task scancelled mid-run is resubmitted (--slurm-retries), the progress shows
//     Slurm's pending reasons, and the bytes are the same;
//   - SIGINT of the coordinator: exit 130, squeue empty within seconds, no output of the
//     interrupted step;
//   - a coordinator killed with -9 and started again takes the shards that finished;
//   - a node killed, Ctrl-C, the node back, a rerun: the rerun resubmits what the first run
//     cancelled and finishes with a local run's bytes;
//   - a job over --slurm-mem: the step fails naming the step, the job and "out of memory"; a
//     rerun gets its own retries (attempt 1 again), and a retry asks for more memory (a list per
//     attempt, or mem_retry_factor) and succeeds; a step's [steps.slurm] table overrides the
//     run's resources; bad values are refused naming file:line;
//   - 2,500 shards with MaxArraySize=1001: three arrays, a local run's bytes;
//   - --slurm-max-jobs 3: never more than 3 tasks of the run in the queue;
//   - --slurm-constraint, --slurm-gpus, --slurm-gres, --slurm-qos, --slurm-extra and --slurm-time
//     reach sbatch (the nodes Slurm chose, scontrol's record of the job);
//   - DDS workers as the tasks of one allocation (sbatch -N2 srun explica worker), the coordinator
//     outside with --distributed: the same bytes as local.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "tests/child_process.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/pipelines/slurm_cluster.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica::test {
namespace {

fs::path& cluster_dir() {
  static fs::path dir = fs::temp_directory_path() / ("explica-slurm-cluster-" + std::to_string(::getpid()));
  return dir;
}

void stop_cluster() {
  static bool stopped = false;
  if (stopped) return;
  stopped = true;
  stop_slurm_cluster(cluster_dir());
  std::error_code ignored;
  fs::remove_all(cluster_dir(), ignored);
}

std::string slurm_conf() { return (cluster_dir() / "slurm.conf").string(); }

// A shell command against the test's cluster.
CommandResult slurm(const std::string& command) { return slurm_command(cluster_dir(), command); }

class SlurmCluster : public ::testing::Environment {
 public:
  void TearDown() override { stop_cluster(); }
};

// The quickstart, small: arguments of `explica run` after the pipeline.
const std::string kSmall = "--set train_problems.count=40 --set test_problems.count=16";

std::vector<std::string> run_argv(const fs::path& out, const std::vector<std::string>& more,
                                  const std::string& poll = "0.3") {
  std::vector<std::string> argv = {EXPLICA_BINARY, "run", "quickstart", "--set", "train_problems.count=40",
                                   "--set", "test_problems.count=16", "--out", out.string()};
  argv.insert(argv.end(), more.begin(), more.end());
  if (std::find(more.begin(), more.end(), "--slurm") != more.end()) argv.insert(argv.end(), {"--slurm-poll", poll});
  return argv;
}

// Those of `ids` only.
std::map<std::string, std::string> only(const std::map<std::string, std::string>& hashes,
                                        const std::vector<std::string>& ids) {
  std::map<std::string, std::string> out;
  for (const auto& id : ids)
    if (hashes.count(id)) out[id] = hashes.at(id);
  return out;
}

const std::map<std::string, std::string>& local_hashes() {
  static std::map<std::string, std::string> hashes = [] {
    const fs::path out = cluster_dir() / "local";
    const auto r = run_explica("run quickstart " + kSmall + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return content_hashes(out);
  }();
  return hashes;
}

std::map<std::string, std::string> env() { return {{"SLURM_CONF", slurm_conf()}}; }

// squeue lines of every job of the cluster still pending or running.
std::string queued() { return slurm("squeue -h -o '%i %T'").output; }

// Waits until squeue shows no job; true if so within `limit`.
bool queue_empties(std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (queued().empty()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

class SlurmTest : public ::testing::Test {
 protected:
  void TearDown() override {
    slurm("scontrol update NodeName=nodea,nodeb State=RESUME");  // after a test that downed one (refused when up)
    slurm("scancel --user=root");
    queue_empties(std::chrono::seconds(10));
  }
};

// A folder whose sbatch, squeue and scontrol note each call in calls.txt, then run Slurm's.
std::map<std::string, std::string> counting_env(const fs::path& dir) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  for (const char* program : {"sbatch", "squeue", "scontrol"}) {
    const std::string real = shell_stdout(std::string("command -v ") + program);
    std::ofstream(bin / program) << "#!/bin/sh\necho \"" << program << " $*\" >> " << (dir / "calls.txt").string()
                                 << "\nexec " << real.substr(0, real.find('\n')) << " \"$@\"\n";
    fs::permissions(bin / program, fs::perms::owner_all);
  }
  auto e = env();
  e["PATH"] = bin.string() + ":" + std::getenv("PATH");
  return e;
}

std::size_t count_lines_starting(const std::string& text, const std::string& prefix) {
  std::size_t n = 0;
  for (std::size_t at = 0; (at = text.find(prefix, at)) != std::string::npos; ++at)
    if (at == 0 || text[at - 1] == '\n') ++n;
  return n;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

nlohmann::json manifest_of(const fs::path& out) { return nlohmann::json::parse(slurp(out / "manifest.json")); }

TEST_F(SlurmTest, QuickstartEqualsALocalRun) {
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  // --slurm-poll 1: the calls are counted below against the wall time.
  const auto argv = run_argv(out, {"--slurm", "--shard-size", "20", "--slurm-keep-logs"}, "1");
  const auto started = std::chrono::steady_clock::now();
  ChildProcess run(argv, dir.path() / "run", counting_env(dir.path()));
  ASSERT_EQ(run.wait(std::chrono::seconds(120)), 0) << run.errors();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_NE(run.errors().find("array task(s)"), std::string::npos) << run.errors();
  EXPECT_NE(run.errors().find("done, 0 failed"), std::string::npos) << "progress line:\n" << run.errors();
  const auto hashes = content_hashes(out);
  ASSERT_EQ(hashes.size(), 9u);
  EXPECT_EQ(hashes, local_hashes());
  EXPECT_FALSE(fs::exists(out / ".explica" / "slurm") && !fs::is_empty(out / ".explica" / "slurm"))
      << "work folders are removed once the step's output is written";
  // One squeue per interval for the whole run (up to 8 steps at once), never one per step; no
  // scontrol for a task squeue still lists (all of them, for MinJobAge).
  const std::string calls = slurp(dir.path() / "calls.txt");
  EXPECT_LE(count_lines_starting(calls, "squeue"), static_cast<std::size_t>(seconds / 1.0) + 2) << calls;
  EXPECT_EQ(count_lines_starting(calls, "scontrol show job"), 0u) << calls;
  EXPECT_EQ(count_lines_starting(calls, "scontrol show config"), 1u) << calls;
  // The manifest and `explica log` say where each step ran; the logs are kept.
  const auto e = manifest_of(out)["steps"]["train_features"]["execution"];
  EXPECT_EQ(e.value("executor", ""), "slurm") << e.dump();
  EXPECT_EQ(e.value("tasks", 0), 6) << e.dump();
  EXPECT_EQ(e.value("attempts", 0), 6) << e.dump();
  ASSERT_TRUE(e.contains("jobs") && e["jobs"].size() == 1u) << e.dump();
  ASSERT_FALSE(e["nodes"].empty()) << e.dump();
  EXPECT_GT(e.value("peak_memory_mb", 0), 0) << e.dump();
  EXPECT_NE(e.value("mem", ""), "") << "a default --mem instead of a whole node's: " << e.dump();
  const fs::path logs = out / e.value("logs", "?");
  std::size_t kept = 0;
  for (std::size_t k = 0; k < 6; ++k)
    kept += fs::exists(logs / ("shard-" + std::to_string(k) + "." + e["jobs"][0].get<std::string>() + "_" +
                               std::to_string(k) + ".txt"));
  EXPECT_EQ(kept, 6u) << "logs in " << logs << ": " << shell_stdout("ls " + logs.string());
  const auto log = run_explica("log quickstart --out " + out.string());
  EXPECT_NE(log.output.find("slurm      train_features: job(s) " + e["jobs"][0].get<std::string>() + " on "),
            std::string::npos) << log.output;
  EXPECT_NE(log.output.find("6 task(s), 6 attempt(s)"), std::string::npos) << log.output;
}

TEST_F(SlurmTest, AScancelledArrayTaskIsResubmittedAndTheBytesAreTheSame) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  ChildProcess run(run_argv(out, {"--only", "train_problems", "--slurm", "--shard-size", "2", "--slurm-retries", "2"}),
                   dir.path() / "run", env());
  // train_problems: 20 tasks on 4 CPUs: the last one is still pending.
  ASSERT_TRUE(run.wait_for_stderr("[train_problems] slurm: job ", std::chrono::seconds(30))) << run.errors();
  std::smatch m;
  const std::string text = run.errors();
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(\[train_problems\] slurm: job (\d+) submitted)"))) << text;
  const std::string task = m[1].str() + "_19";
  slurm("scancel " + task);
  ASSERT_EQ(run.wait(std::chrono::seconds(90)), 0) << run.errors();
  // A pending array task cancelled leaves the queue at once: Slurm keeps no state for it.
  EXPECT_NE(run.errors().find("job " + task + " (shard 19 of 20) failed: "), std::string::npos) << run.errors();
  EXPECT_NE(run.errors().find("resubmitting (attempt 2 of 3"), std::string::npos) << run.errors();
  // 20 tasks on 4 CPUs: Slurm says why the others wait.
  EXPECT_TRUE(std::regex_search(run.errors(), std::regex(R"(pending \((Priority|Resources) \d+)"))) << run.errors();
  EXPECT_EQ(content_hashes(out), only(local_hashes(), {"train_problems"}));
}

TEST_F(SlurmTest, SigintCancelsEveryJobAndLeavesNoCompleteLookingOutput) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  ChildProcess run(run_argv(out, {"--only", "train_problems", "--slurm", "--shard-size", "1"}), dir.path() / "run", env());
  ASSERT_TRUE(run.wait_for_stderr("[train_problems] slurm: job ", std::chrono::seconds(30))) << run.errors();
  run.send_signal(SIGINT);
  EXPECT_EQ(run.wait(std::chrono::seconds(20)), 130) << run.errors();
  EXPECT_NE(run.errors().find("interrupted (SIGINT): every job of this run was cancelled"), std::string::npos)
      << run.errors();
  EXPECT_TRUE(queue_empties(std::chrono::seconds(5))) << "still queued:\n" << queued();
  EXPECT_FALSE(fs::exists(out / "train_problems.rec")) << "the interrupted step's output must not exist";
  EXPECT_EQ(content_hashes(out).count("train_problems"), 0u);
}

TEST_F(SlurmTest, ACoordinatorKilledAndStartedAgainTakesTheFinishedShards) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  const auto argv = run_argv(out, {"--only", "train_problems", "--only", "train_plans", "--slurm", "--shard-size", "4"});
  std::string first_errors;
  {
    ChildProcess first(argv, dir.path() / "first", env());
    ASSERT_TRUE(first.wait_for_stderr("[train_plans] slurm: job ", std::chrono::seconds(40))) << first.errors();
    first.kill_hard();
    first_errors = first.errors();
  }
  ChildProcess second(argv, dir.path() / "second", env());
  ASSERT_EQ(second.wait(std::chrono::seconds(90)), 0) << second.errors();
  EXPECT_NE(second.errors().find("[train_plans] slurm: resuming"), std::string::npos)
      << "first:\n" << first_errors << "second:\n" << second.errors();
  EXPECT_EQ(content_hashes(out), only(local_hashes(), {"train_problems", "train_plans"}));
}

// One step whose task (explica's own ~16 MB) outgrows a few MB for more than Slurm's one-second
// memory poll: 100,000 problems in one task (about 5 s on an idle machine; 20,000 took 1 s there,
// finishing before the first poll).  Its stderr; the run must exit `code` (2: the step failed).
std::string run_big_step(const fs::path& dir, const std::string& step_table, const std::string& mem,
                         const std::vector<std::string>& more = {}, int code = 2) {
  const fs::path pipeline = dir / "big.toml";
  std::ofstream(pipeline) << "name = \"big\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\nstage = \"generate\"\n"
                          << "parameters = { domain = \"rover\", count = 100000, seed = 1 }\n" << step_table;
  std::vector<std::string> argv = {EXPLICA_BINARY, "run", pipeline.string(), "--out", (dir / "out").string(), "--slurm",
                                   "--shard-size", "1000000", "--slurm-mem", mem, "--slurm-poll", "0.3"};
  argv.insert(argv.end(), more.begin(), more.end());
  ChildProcess run(argv, dir / ("run-" + std::to_string(code) + "-" + mem), env());
  EXPECT_EQ(run.wait(std::chrono::seconds(120)), code) << run.errors();
  return run.errors();
}

TEST_F(SlurmTest, AJobOverSlurmMemFailsNamingTheStepAndTheJob) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const std::string e = run_big_step(dir.path(), "", "4M");
  EXPECT_NE(e.find("step problems: Slurm job "), std::string::npos) << e;
  EXPECT_NE(e.find("out of memory: it exceeded --slurm-mem 4M"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeded memory limit"), std::string::npos) << "the log's last lines:\n" << e;
}

// Issue 36: the attempts of an earlier run used up the retries of the next ("failed after 2
// attempt(s)" at once).  Each run has its own: the rerun's first attempt fails again, its retry
// asks for the list's second value and succeeds.
TEST_F(SlurmTest, ARerunAfterAFailureGetsItsOwnRetries) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const std::string first = run_big_step(dir.path(), "", "4M");
  EXPECT_NE(first.find("failed after 1 attempt(s): out of memory"), std::string::npos) << first;
  const std::string second = run_big_step(dir.path(), "", "4M,1G", {"--slurm-retries", "1"}, 0);
  EXPECT_NE(second.find("failed: out of memory: it exceeded --slurm-mem 4M"), std::string::npos) << second;
  EXPECT_NE(second.find("resubmitting (attempt 2 of 2, --mem 1G)"), std::string::npos) << second;
  const auto e = manifest_of(dir.path() / "out")["steps"]["problems"]["execution"];
  EXPECT_EQ(e.value("attempts", 0), 2) << e.dump();
  EXPECT_EQ(e.value("failed_attempts", 0), 1) << e.dump();
}

// mem_retry_factor in the step's table: 8M x 100 = 800M on the retry.
TEST_F(SlurmTest, AJobOverItsMemoryIsRetriedWithMoreAndSucceeds) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const std::string e =
      run_big_step(dir.path(), "[steps.slurm]\nmem = \"8M\"\nmem_retry_factor = 100\n", "1G", {"--slurm-retries", "2"}, 0);
  EXPECT_NE(e.find("out of memory: it exceeded --slurm-mem 8M"), std::string::npos) << e;
  EXPECT_NE(e.find("resubmitting (attempt 2 of 3, --mem 800M)"), std::string::npos) << e;
  EXPECT_EQ(count(e, "resubmitting"), 1u) << e;
  const auto log = run_explica("log " + (dir.path() / "big.toml").string() + " --out " + (dir.path() / "out").string());
  EXPECT_NE(log.output.find("1 task(s), 2 attempt(s)"), std::string::npos) << log.output;
}

TEST_F(SlurmTest, AStepsSlurmTableOverridesTheRunsResources) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const std::string e = run_big_step(dir.path(), "[steps.slurm]\nmem = \"3M\"\n", "1G");
  EXPECT_NE(e.find("out of memory: it exceeded --slurm-mem 3M"), std::string::npos) << e;
  const fs::path pipeline = dir.path() / "big.toml";
  // A misspelt key is an error naming the file and line, before anything is submitted.
  std::ofstream(pipeline) << "name = \"big\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\nstage = \"generate\"\n"
                          << "[steps.slurm]\nmemory = \"3M\"\n";
  const auto bad = run_explica("run " + pipeline.string() + " --slurm --dry-run");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("big.toml:7"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("unknown key 'memory' in [steps.slurm]"), std::string::npos) << bad.output;
  // Values in Slurm's formats, and no argument explica sets itself; flags checked the same way.
  std::ofstream(pipeline) << "name = \"big\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\nstage = \"generate\"\n"
                          << "[steps.slurm]\nmem = [\"2G\", \"4X\"]\n";
  const auto mem = run_explica("run " + pipeline.string() + " --slurm --dry-run");
  EXPECT_EQ(mem.exit_code, 2) << mem.output;
  EXPECT_NE(mem.output.find("big.toml:7:7: slurm.mem 4X: not a Slurm memory size"), std::string::npos) << mem.output;
  std::ofstream(pipeline) << "name = \"big\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\nstage = \"generate\"\n"
                          << "[steps.slurm]\nextra = [\"--exclusive\", \"--array=1-3\"]\n";
  const auto extra = run_explica("run " + pipeline.string() + " --slurm --dry-run");
  EXPECT_EQ(extra.exit_code, 2) << extra.output;
  EXPECT_NE(extra.output.find("big.toml:7:9: slurm.extra --array=1-3: explica sets --array itself"), std::string::npos)
      << extra.output;
  const auto time = run_explica("run quickstart --slurm --dry-run --slurm-time 30,2h");
  EXPECT_EQ(time.exit_code, 2) << time.output;
  EXPECT_NE(time.output.find("option --slurm-time"), std::string::npos) << time.output;
  const auto factor = run_explica("run quickstart --slurm --dry-run --slurm-mem-retry-factor nan");
  EXPECT_EQ(factor.exit_code, 2) << factor.output;
  EXPECT_NE(factor.output.find("option --slurm-mem-retry-factor = nan: must be a finite number"), std::string::npos)
      << factor.output;
}

// A one-step pipeline generating `count` problems (its [steps.slurm] table after it).
fs::path generate_pipeline(const fs::path& dir, const std::string& name, int count, const std::string& more = "") {
  const fs::path pipeline = dir / (name + ".toml");
  std::ofstream(pipeline) << "name = \"" << name << "\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\n"
                          << "stage = \"generate\"\nparameters = { domain = \"rover\", count = " << count
                          << ", seed = 3 }\n" << more;
  return pipeline;
}

std::string local_content_hash(const fs::path& pipeline, const fs::path& out) {
  const auto r = run_explica("run " + pipeline.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return content_hashes(out)["problems"];
}

// --slurm-max-jobs 3: 12 tasks trickle in, never more than 3 in the queue (squeue sampled).
TEST_F(SlurmTest, SlurmMaxJobsBoundsTheTasksInTheQueue) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path pipeline = generate_pipeline(dir.path(), "few", 24);
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--out", (dir.path() / "slurm").string(), "--slurm",
                    "--shard-size", "2", "--slurm-max-jobs", "3", "--slurm-poll", "0.3"},
                   dir.path() / "run", env());
  std::size_t most = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (run.errors().find("records in") == std::string::npos && run.errors().find("explica: ") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    const std::string q = slurm("squeue -h -r -t PD,R,CG,CF -o %i").output;
    most = std::max<std::size_t>(most, count(q, "\n"));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  ASSERT_EQ(run.wait(std::chrono::seconds(30)), 0) << run.errors();
  EXPECT_LE(most, 3u);
  EXPECT_GE(count(run.errors(), "submitted: "), 4u) << run.errors();
  EXPECT_NE(run.errors().find("held by --slurm-max-jobs"), std::string::npos) << run.errors();
  EXPECT_EQ(content_hashes(dir.path() / "slurm")["problems"], local_content_hash(pipeline, dir.path() / "local"));
}

// The resource flags and keys reach sbatch: nodea alone has the feature "fast", nodeb alone GPUs.
TEST_F(SlurmTest, ConstraintGpusGresQosExtraAndTimeReachSbatch) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path pipeline = dir.path() / "resources.toml";
  std::ofstream(pipeline) << "name = \"resources\"\noutput_dir = \"out\"\n";
  const std::pair<const char*, const char*> steps[] = {
      {"fast", "constraint = \"fast\"\nqos = \"normal\"\nextra = [\"--comment=two words\"]\n"},
      {"gpus", "gpus = \"1\"\n"},
      {"gres", "gres = \"gpu:1\"\n"}};
  for (const auto& [id, table] : steps)
    std::ofstream(pipeline, std::ios::app) << "[[steps]]\nid = \"" << id << "\"\nstage = \"generate\"\n"
                                           << "parameters = { domain = \"rover\", count = 4, seed = 5 }\n[steps.slurm]\n"
                                           << table;
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--out", (dir.path() / "out").string(), "--slurm",
                    "--shard-size", "2", "--slurm-poll", "0.3", "--slurm-time", "7"},
                   dir.path() / "run", counting_env(dir.path()));
  ASSERT_EQ(run.wait(std::chrono::seconds(90)), 0) << run.errors();
  const auto steps_json = manifest_of(dir.path() / "out")["steps"];
  EXPECT_EQ(steps_json["fast"]["execution"]["nodes"], nlohmann::json::array({"nodea"})) << steps_json.dump();
  EXPECT_EQ(steps_json["gpus"]["execution"]["nodes"], nlohmann::json::array({"nodeb"})) << steps_json.dump();
  EXPECT_EQ(steps_json["gres"]["execution"]["nodes"], nlohmann::json::array({"nodeb"})) << steps_json.dump();
  const std::string job = steps_json["fast"]["execution"]["jobs"][0].get<std::string>();
  const std::string shown = slurm("scontrol show job " + job + "_0").output;
  EXPECT_NE(shown.find("Comment=two words"), std::string::npos) << shown;
  EXPECT_NE(shown.find("TimeLimit=00:07:00"), std::string::npos) << shown;
  const std::string calls = slurp(dir.path() / "calls.txt");  // no accounting here: scontrol shows no QOS
  for (const char* argument : {" --qos=normal ", " --constraint=fast ", " --gpus=1 ", " --gres=gpu:1 ", " --time=7 "})
    EXPECT_NE(calls.find(argument), std::string::npos) << argument << " in\n" << calls;
}

// A node that fails under running tasks: Slurm requeues them (no failed attempt of explica's), the
// progress says so, and the bytes are a local run's.  (Slurm holds a requeued task back for a
// while — BeginTime — which the test cuts short with StartTime=now.)
TEST_F(SlurmTest, TasksANodeFailureRequeuedAreShownAsRequeuedAndFinish) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  ChildProcess run(run_argv(out, {"--only", "train_problems", "--slurm", "--shard-size", "1"}), dir.path() / "run", env());
  ASSERT_TRUE(run.wait_for_stderr("[train_problems] slurm: job ", std::chrono::seconds(60))) << run.errors();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (slurm("squeue -h -r -t R -w nodea -o %i").output.empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(slurm("squeue -h -r -t R -w nodea -o %i").output.empty()) << "no task ran on nodea:\n" << run.errors();
  ASSERT_EQ(slurm("scontrol update NodeName=nodea State=DOWN Reason=explica-test").exit_code, 0);
  EXPECT_TRUE(run.wait_for_stderr("requeued", std::chrono::seconds(20))) << run.errors();
  slurm("scontrol update NodeName=nodea State=RESUME");
  for (const auto& line : split_lines(slurm("squeue -h -r -t PD -O 'JobArrayID:|,RestartCnt:|'").output))
    if (line.find("|0|") == std::string::npos && line.find('|') != std::string::npos)
      slurm("scontrol update JobId=" + line.substr(0, line.find('|')) + " StartTime=now");
  ASSERT_EQ(run.wait(std::chrono::seconds(90)), 0) << run.errors();
  EXPECT_EQ(run.errors().find("failed:"), std::string::npos) << run.errors();
  EXPECT_EQ(content_hashes(out), only(local_hashes(), {"train_problems"}));
}

// Issue 36: a node killed, Ctrl-C, the node back, a rerun — the rerun followed the old task,
// which ended CANCELLED by the first run's scancel, and failed the step.  Now the first run notes
// what it cancelled and the rerun resubmits it.
TEST_F(SlurmTest, ANodeKilledThenCtrlCThenARerunSucceeds) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  const auto argv = run_argv(out, {"--only", "train_problems", "--slurm", "--shard-size", "1"});
  {
    ChildProcess first(argv, dir.path() / "first", env());
    ASSERT_TRUE(first.wait_for_stderr("[train_problems] slurm: job ", std::chrono::seconds(30))) << first.errors();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (slurm("squeue -h -r -t R -w nodea -o %i").output.empty() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_FALSE(slurm("squeue -h -r -t R -w nodea -o %i").output.empty()) << "no task ran on nodea";
    run_shell(slurm_cluster_script().string() + " kill-node " + cluster_dir().string() + " nodea");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    first.send_signal(SIGINT);
    EXPECT_EQ(first.wait(std::chrono::seconds(20)), 130) << first.errors();
  }
  const auto back = run_shell(slurm_cluster_script().string() + " start-node " + cluster_dir().string() + " nodea 2>&1");
  ASSERT_EQ(back.exit_code, 0) << back.output;
  ChildProcess second(argv, dir.path() / "second", env());
  ASSERT_EQ(second.wait(std::chrono::seconds(120)), 0) << second.errors();
  EXPECT_EQ(second.errors().find("failed:"), std::string::npos) << second.errors();
  EXPECT_EQ(second.errors().find("failed after"), std::string::npos) << second.errors();
  EXPECT_NE(second.errors().find("0 still queued are followed"), std::string::npos) << second.errors();
  EXPECT_EQ(content_hashes(out), only(local_hashes(), {"train_problems"}));
}

TEST_F(SlurmTest, DdsWorkersAsTheTasksOfOneAllocation) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  const std::string net = slurm_cluster_net(cluster_dir());
  ASSERT_FALSE(net.empty());
  const std::string domain = test_domain(3);
  const auto submitted = slurm("CYCLONEDDS_URI=file://" + write_slurm_dds_config(dir.path(), net, false).string() + " sbatch --parsable -N2 " +
                               "--ntasks-per-node=1 --output=" + (dir.path() / "workers-%j.txt").string() +
                               " --wrap '" + EXPLICA_BINARY + " --version >/dev/null && srun " + EXPLICA_BINARY +
                               " worker --domain " + domain + " --threads 1'");
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  const std::string job = submitted.output.substr(0, submitted.output.find_first_of(";\n"));
  const fs::path out = dir.path() / "dds";
  ChildProcess run(run_argv(out, {"--distributed", "--domain", domain, "--min-workers", "2", "--shard-size", "8",
                                  "--wait", "30"}),
                   dir.path() / "run",
                   {{"CYCLONEDDS_URI", "file://" + write_slurm_dds_config(dir.path(), net, true).string()}});
  const int code = run.wait(std::chrono::seconds(90));
  slurm("scancel " + job);
  ASSERT_EQ(code, 0) << run.errors() << "\nworkers:\n" << slurm("cat " + (dir.path() / ("workers-" + job + ".txt")).string()).output;
  EXPECT_EQ(content_hashes(out), local_hashes());
  std::smatch m;
  const std::string e = run.errors();
  EXPECT_TRUE(std::regex_search(e, m, std::regex("joined[\\s\\S]*joined"))) << "two workers joined:\n" << e;
}

// Slurm refuses an array index at or above MaxArraySize (1001 by default): "sbatch: error: ...
// Invalid job array specification" for 1,002 shards and more, before.  The wide partition gives
// each node 16 CPUs (slurm_cluster.sh), so 2,500 one-problem tasks take a minute or more.  Last of
// the binary: slurmctld keeps the 2,500 finished tasks for MinJobAge, which slowed the tests after it.
TEST_F(SlurmTest, TwoThousandFiveHundredShardsAreCutIntoArraysOfMaxArraySize) {
  if (sanitized()) GTEST_SKIP() << "Release only (time budget)";
  ScratchDirectory dir("explica-slurm");
  ASSERT_NE(slurm("scontrol show config").output.find("MaxArraySize            = 1001"), std::string::npos);
  const fs::path pipeline = generate_pipeline(dir.path(), "many", 2500);
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--out", (dir.path() / "slurm").string(), "--slurm",
                    "--shard-size", "1", "--slurm-max-jobs", "0", "--slurm-partition", "wide", "--slurm-poll", "0.5"},
                   dir.path() / "run", env());
  ASSERT_EQ(run.wait(std::chrono::seconds(600)), 0) << run.errors();
  const std::string e = run.errors();
  EXPECT_NE(e.find("submitted: 1001 array task(s) of up to 1 records each (attempt 1"), std::string::npos) << e;
  EXPECT_NE(e.find("submitted: 1001 array task(s) of up to 1 records each, shards 1001 + index"), std::string::npos) << e;
  EXPECT_NE(e.find("submitted: 498 array task(s) of up to 1 records each, shards 2002 + index"), std::string::npos) << e;
  EXPECT_EQ(count(e, "submitted: "), 3u) << e;
  EXPECT_EQ(content_hashes(dir.path() / "slurm")["problems"], local_content_hash(pipeline, dir.path() / "local"));
}

}  // namespace
}  // namespace explica::test

int main(int argc, char** argv) {
  using namespace explica::test;
  ::testing::InitGoogleTest(&argc, argv);
  if (::testing::GTEST_FLAG(list_tests)) return RUN_ALL_TESTS();  // no cluster for a listing
  // A cluster of an earlier run of this binary that was killed (SIGKILL by a time limit cannot
  // be caught): its daemons, namespaces and veths go first.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::temp_directory_path(), ec)) {
    long pid = 0;
    if (std::sscanf(entry.path().filename().c_str(), "explica-slurm-cluster-%ld", &pid) != 1 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0) continue;
    stop_slurm_cluster(entry.path());
    fs::remove_all(entry.path(), ec);
  }
  const auto started = start_slurm_cluster(cluster_dir());
  if (started.exit_code != 0) {
    std::printf("Slurm cluster: %s\n", started.output.c_str());
    stop_cluster();
    return started.exit_code == 77 ? 77 : 1;
  }
  std::atexit(stop_cluster);
  ::testing::AddGlobalTestEnvironment(new SlurmCluster);
  return RUN_ALL_TESTS();
}
