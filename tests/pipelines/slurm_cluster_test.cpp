// explica on a real Slurm (issue 25): a two-node cluster started once for this test binary by
// tests/pipelines/slurm_cluster.sh (munged, slurmctld, one slurmd per network namespace, veth
// pairs into a bridge; only addresses it made), stopped — daemons, namespaces, veths, bridge —
// when the binary ends, also after a failed assertion (the environment's TearDown, and atexit
// for an exit from inside a test); a binary killed outright has its cluster removed by the next.  Where the cluster cannot start (not root, packages missing)
// the binary prints why and exits 77, which ctest reports as skipped.
//
// The pipeline is the quickstart with fewer problems (--set), so a run takes a few seconds:
//   - quickstart --slurm equals a local run: every content_hash of manifest.json;
//   - one array task scancelled mid-run is resubmitted (--slurm-retries) and the bytes are the same;
//   - SIGINT of the coordinator: exit 130, squeue empty within seconds, no output of the
//     interrupted step;
//   - a coordinator killed with -9 and started again takes the shards that finished;
//   - a job over --slurm-mem: the step fails naming the step, the job and "out of memory"; a
//     step's [steps.slurm] table overrides the run's resources;
//   - DDS workers as the tasks of one allocation (sbatch -N2 srun explica worker), the coordinator
//     outside with --distributed: the same bytes as local.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <thread>

#include "tests/child_process.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/pipelines/distributed_test_support.hpp"
#include "tests/pipelines/slurm_cluster.hpp"
#include "tests/scratch_directory.hpp"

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

std::vector<std::string> run_argv(const fs::path& out, const std::vector<std::string>& more) {
  std::vector<std::string> argv = {EXPLICA_BINARY, "run", "quickstart", "--set", "train_problems.count=40",
                                   "--set", "test_problems.count=16", "--out", out.string()};
  argv.insert(argv.end(), more.begin(), more.end());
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
    slurm("scancel --user=root");
    queue_empties(std::chrono::seconds(10));
  }
};

TEST_F(SlurmTest, QuickstartEqualsALocalRun) {
  ScratchDirectory dir("explica-slurm");
  const fs::path out = dir.path() / "slurm";
  ChildProcess run(run_argv(out, {"--slurm", "--shard-size", "20"}), dir.path() / "run", env());
  ASSERT_EQ(run.wait(std::chrono::seconds(90)), 0) << run.errors();
  EXPECT_NE(run.errors().find("array task(s)"), std::string::npos) << run.errors();
  EXPECT_NE(run.errors().find("done, 0 failed"), std::string::npos) << "progress line:\n" << run.errors();
  const auto hashes = content_hashes(out);
  ASSERT_EQ(hashes.size(), 9u);
  EXPECT_EQ(hashes, local_hashes());
  EXPECT_FALSE(fs::exists(out / ".explica" / "slurm") && !fs::is_empty(out / ".explica" / "slurm"))
      << "work folders are removed once the step's output is written";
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
  EXPECT_NE(run.errors().find("resubmitting (attempt 2 of 3)"), std::string::npos) << run.errors();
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
  {
    ChildProcess first(argv, dir.path() / "first", env());
    ASSERT_TRUE(first.wait_for_stderr("[train_plans] slurm: job ", std::chrono::seconds(40))) << first.errors();
    first.kill_hard();
  }
  ChildProcess second(argv, dir.path() / "second", env());
  ASSERT_EQ(second.wait(std::chrono::seconds(90)), 0) << second.errors();
  EXPECT_NE(second.errors().find("[train_plans] slurm: resuming"), std::string::npos) << second.errors();
  EXPECT_EQ(content_hashes(out), only(local_hashes(), {"train_problems", "train_plans"}));
}

// One step whose task (explica's own ~16 MB) outgrows a few MB for more than Slurm's one-second
// memory poll: 100,000 problems in one task (about 5 s on an idle machine; 20,000 took 1 s there,
// finishing before the first poll).  Its stderr; the run must fail (exit 2).
std::string run_big_step(const fs::path& dir, const std::string& step_table, const std::string& mem) {
  const fs::path pipeline = dir / "big.toml";
  std::ofstream(pipeline) << "name = \"big\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\nstage = \"generate\"\n"
                          << "parameters = { domain = \"rover\", count = 100000, seed = 1 }\n" << step_table;
  ChildProcess run({EXPLICA_BINARY, "run", pipeline.string(), "--out", (dir / "out").string(), "--slurm",
                    "--shard-size", "1000000", "--slurm-mem", mem},
                   dir / "run", env());
  EXPECT_EQ(run.wait(std::chrono::seconds(90)), 2) << run.errors();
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
