// Distributed-run benchmark (issue 16, item 5): solve (FF) and synthesize (FF-EXPD) of a few
// hundred rover problems, run
//   local      `explica run` with every stage at threads = 1
//   dist-1     `explica run --distributed` with one `explica worker --threads 1`
//   dist-2     the same with two workers
// on loopback (explica's default Cyclone config) or, with --netns, across two network namespaces
// joined by a veth pair that the bench makes and removes itself (root only; addresses
// 10.231.N.1/2 on that pair only): the coordinator in one, the workers in the other, so every
// shard and result crosses the link; or, with --slurm, with the workers started as the tasks of one
// Slurm allocation on the two nodes of the test cluster (tests/pipelines/slurm_cluster.sh, started
// and stopped here, root only: munged, slurmctld, one slurmd per network namespace, veth pairs
// into a bridge; `sbatch -N W --ntasks-per-node=1 --wrap "srun explica worker"`, so two workers
// run on two nodes), the coordinator outside on the bridge.  It prints per step wall seconds (the manifest's),
// records/s, the speed-up of two workers over one (goal >= 1.8x on a 2-core machine) and the
// cost of --distributed with one worker against the local one-thread run (goal <= 10 % slower),
// then CPU seconds per process (coordinator, each worker; the local run of the same steps) and
// the worker CPU a shard costs beside its records (from a run in shards of 1 against one of
// one shard per step), which a shared machine's load changes little.  Each run's outputs are
// checked equal to the local run's (content hashes).  The model synthesize uses is trained once,
// by the local run, and copied.
//
//   distributed_bench [--problems N (300)] [--shard-size R (explica's default)] [--max-evaluations E (20000)]
//                     [--netns | --slurm] [--overhead] [--domain D (pid-derived)] [--work DIR (a temporary folder)]
//
// On a shared machine: compare ratios and CPU seconds, and give the load average beside them.
#include <fmt/core.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/pipelines/slurm_cluster.hpp"
#include "tests/pipelines/two_hosts.hpp"

namespace fs = std::filesystem;

namespace {

pid_t spawn(const std::vector<std::string>& argv, const fs::path& log, const std::string& cyclone_uri = "") {
  std::fflush(stdout);  // or the child's freopen writes what this process had not yet written
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!cyclone_uri.empty()) ::setenv("CYCLONEDDS_URI", cyclone_uri.c_str(), 1);
    std::freopen(log.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());  // `ip` (--netns) from PATH
    ::_exit(127);
  }
  return pid;
}

// CPU seconds (user + system) so far of a process that is not this one's child (a Slurm task);
// -1 when it is gone.
double cpu_seconds_of(long pid) {
  std::ifstream in(fmt::format("/proc/{}/stat", pid));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto paren = text.rfind(')');
  if (paren == std::string::npos) return -1;
  std::istringstream fields(text.substr(paren + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {  // field 3 is the state; 14 utime, 15 stime
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / double(::sysconf(_SC_CLK_TCK));
}

// The pid a worker's log names ("explica worker NAME (host H, pid P): joined ...").
long worker_pid(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find(", pid ");
    if (line.find("joined DDS domain") != std::string::npos && at != std::string::npos)
      return std::atol(line.c_str() + at + 6);
  }
  return 0;
}

// CPU seconds (user + system) of the process waited for last.
double last_cpu_seconds = 0;

int wait_for(pid_t pid) {
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  last_cpu_seconds = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                     1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Step {
  double seconds = 0;
  std::uint64_t records = 0;
  std::string hash;
};

std::map<std::string, Step> manifest_steps(const fs::path& dir) {
  std::ifstream in(dir / "manifest.json");
  std::map<std::string, Step> steps;
  const auto j = nlohmann::json::parse(in);
  for (const auto& [id, e] : j.at("steps").items())
    steps[id] = {e.at("seconds").get<double>(), e.at("record_count").get<std::uint64_t>(),
                 e.at("content_hash").get<std::string>()};
  return steps;
}

// Seconds a worker's log says its shards of `step` took ("step S shard K/N done (... , T s)").
double shard_seconds(const fs::path& log, const std::string& step) {
  std::ifstream in(log);
  std::string line;
  double total = 0;
  const std::string marker = "step " + step + " shard ";
  while (std::getline(in, line)) {
    if (line.find(marker) == std::string::npos || line.find(" done (") == std::string::npos) continue;
    const auto comma = line.rfind(", ");
    if (comma != std::string::npos) total += std::atof(line.c_str() + comma + 2);
  }
  return total;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"distributed_bench: solve and synthesize over explica workers vs a local run"};
  int problems = 300, shard_size = 0, max_evaluations = 20000;
  bool netns = false, slurm = false, overhead = false;
  int domain = 100 + ::getpid() % 120;
  std::string work;
  app.add_option("--problems", problems, "rover problems solved and synthesized");
  app.add_option("--shard-size", shard_size, "records per shard (default: explica run's own default)");
  app.add_flag("--netns", netns, "coordinator and workers in two network namespaces joined by a veth pair (root)");
  app.add_flag("--slurm", slurm,
               "workers as the tasks of one Slurm allocation on the two nodes of the test cluster, the coordinator "
               "outside (root; starts and stops the cluster)")
      ->excludes(app.get_option("--netns"));
  app.add_flag("--overhead", overhead, "also measure the worker CPU per shard (two more one-worker runs)");
  app.add_option("--max-evaluations", max_evaluations, "synthesize's evaluation limit per problem");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--work", work, "working folder (kept)");
  CLI11_PARSE(app, argc, argv);
  const bool keep = !work.empty();
  const fs::path dir = fs::absolute(keep ? fs::path(work) : fs::temp_directory_path() / fmt::format("explica-dbench-{}", ::getpid()));
  fs::create_directories(dir);
  const std::string explica = EXPLICA_BINARY;
  if (!std::getenv("CYCLONEDDS_URI"))
    ::setenv("CYCLONEDDS_URI", (std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml").c_str(), 1);

  const fs::path toml = dir / "bench.toml";
  {
    std::ofstream out(toml);
    out << "name = \"distributed_bench\"\noutput_dir = \"out\"\n"
        << "[[steps]]\nid = \"train_problems\"\nstage = \"generate\"\nparameters = { domain = \"rover\", count = 60, seed = 1 }\n"
        << "[[steps]]\nid = \"train_plans\"\nstage = \"solve\"\ninputs = { problems = \"train_problems\" }\nparameters = { threads = 1 }\n"
        << "[[steps]]\nid = \"train_labeled\"\nstage = \"label\"\ninputs = { plans = \"train_plans\" }\nparameters = { labeler = \"rover-oracle\", threads = 1 }\n"
        << "[[steps]]\nid = \"train_features\"\nstage = \"featurize\"\ninputs = { plans = \"train_labeled\" }\nparameters = { templates = \"ours\", label_scheme = \"pair\" }\n"
        << "[[steps]]\nid = \"model\"\nstage = \"train\"\ninputs = { sequences = \"train_features\" }\nparameters = { c2 = 1.0, threads = 1 }\n"
        << "[[steps]]\nid = \"problems\"\nstage = \"generate\"\nparameters = { domain = \"rover\", count = " << problems
        << ", seed = 7, min_hidden = 1, max_hidden = 4 }\n"
        << "[[steps]]\nid = \"solve\"\nstage = \"solve\"\ninputs = { problems = \"problems\" }\nparameters = { search = \"ff\", threads = 1 }\n"
        << "[[steps]]\nid = \"synthesize\"\nstage = \"synthesize\"\ninputs = { problems = \"problems\", model = \"model\" }\n"
        << "parameters = { mode = \"theta\", alpha = 1.0, max_evaluations = " << max_evaluations << ", threads = 1 }\n";
  }
  // --netns: the coordinator in namespace A, the workers in B (made here, removed at the end).
  std::unique_ptr<explica::test::TwoHosts> hosts;
  std::vector<std::string> coordinator_prefix, worker_prefix;
  std::string coordinator_uri, worker_uri;
  if (netns) {
    if (::geteuid() != 0) {
      fmt::print(stderr, "--netns needs root (ip netns)\n");
      return 2;
    }
    hosts = std::make_unique<explica::test::TwoHosts>();
    if (!hosts->problem().empty()) {
      fmt::print(stderr, "--netns: {}\n", hosts->problem());
      return 2;
    }
    coordinator_prefix = hosts->prefix_a();
    worker_prefix = hosts->prefix_b();
    coordinator_uri = "file://" + hosts->write_config(dir, true).string();
    worker_uri = "file://" + hosts->write_config(dir, false).string();
  }
  // --slurm: the cluster lives in DIR/cluster; stopped (daemons, namespaces, bridge) on every way
  // out of main below, including std::exit after a failed run (atexit).
  static fs::path cluster;
  if (slurm) {
    cluster = dir / "cluster";
    std::error_code ignored;
    fs::permissions(dir, fs::perms::others_exec | fs::perms::group_exec, fs::perm_options::add, ignored);  // munged
    const auto started = explica::test::start_slurm_cluster(cluster);
    if (started.exit_code != 0) {
      explica::test::stop_slurm_cluster(cluster);
      fmt::print(stderr, "--slurm: the test cluster did not start: {}", started.output);
      return 2;
    }
    std::atexit([] { explica::test::stop_slurm_cluster(cluster); });
    const std::string net = explica::test::slurm_cluster_net(cluster);
    coordinator_uri = "file://" + explica::test::write_slurm_dds_config(dir, net, true).string();
    worker_uri = "file://" + explica::test::write_slurm_dds_config(dir, net, false).string();
  }
  const auto prefixed = [](std::vector<std::string> prefix, const std::vector<std::string>& command) {
    prefix.insert(prefix.end(), command.begin(), command.end());
    return prefix;
  };
  fmt::print("distributed_bench: {} rover problems, shard size {}, synthesize max_evaluations {}, domain {}, {}, in {}\n",
             problems, shard_size ? std::to_string(shard_size) : std::string("explica's default"), max_evaluations,
             domain,
             slurm   ? "workers as Slurm tasks on the two nodes of the test cluster (network namespaces, bridge)"
             : netns ? "coordinator and workers in two network namespaces (veth)"
                     : "loopback",
             dir.string());
  std::fflush(stdout);
  const fs::path local = dir / "local";
  if (wait_for(spawn({explica, "run", toml.string(), "--out", local.string()}, dir / "local.log")) != 0) {
    fmt::print(stderr, "the local run failed: see {}\n", (dir / "local.log").string());
    return 1;
  }
  // The same steps again, forced, for their CPU seconds beside the distributed runs'.
  const fs::path local_again = dir / "local-again";
  fs::remove_all(local_again);
  fs::copy(local, local_again, fs::copy_options::recursive);
  if (wait_for(spawn({explica, "run", toml.string(), "--force", "--only", "problems", "--only", "solve", "--only",
                      "synthesize", "--out", local_again.string()},
                     dir / "local-again.log")) != 0) {
    fmt::print(stderr, "the local run failed: see {}\n", (dir / "local-again.log").string());
    return 1;
  }
  const double local_cpu = last_cpu_seconds;
  const auto reference = manifest_steps(local_again);

  // A distributed run with `workers` workers: the other outputs are the local run's (copied), so
  // only problems (generate), solve and synthesize run, forced.  The first of them absorbs the
  // wait for the workers' discovery (--min-workers), so solve's and synthesize's seconds do not.
  struct Cpu {
    double coordinator = 0;
    std::vector<double> workers;
    double total() const {
      double t = coordinator;
      for (double w : workers) t += w;
      return t;
    }
  };
  std::map<std::string, Cpu> cpu;
  std::map<std::string, std::string> slurm_jobs;  // --slurm: run name -> its job and nodes
  auto distributed = [&](int workers, int shard, const std::string& name) {
    const fs::path out = dir / name;
    fs::remove_all(out);
    fs::copy(local, out, fs::copy_options::recursive);
    std::vector<pid_t> pids;
    std::string job;  // --slurm: the allocation whose tasks are the workers
    if (slurm) {
      // One task per node: two workers run on two nodes.  Each task's stderr is its own log.
      const auto submitted = explica::test::slurm_command(
          cluster, fmt::format("CYCLONEDDS_URI={} sbatch --parsable -N{} --ntasks-per-node=1 --output={} --wrap '"
                               "srun --error={} {} worker --domain {} --threads 1'",
                               worker_uri, workers, (dir / (name + "-sbatch.txt")).string(),
                               (dir / (name + "-worker-%t.log")).string(), explica, domain));
      if (submitted.exit_code != 0) {
        fmt::print(stderr, "sbatch of the workers failed: {}", submitted.output);
        std::exit(1);
      }
      job = submitted.output.substr(0, submitted.output.find_first_of(";\n"));
    }
    for (int w = 0; w < workers && !slurm; ++w)
      pids.push_back(spawn(prefixed(worker_prefix, {explica, "worker", "--domain", std::to_string(domain), "--threads",
                                                    "1", "--name", fmt::format("bench{}", w)}),
                           dir / fmt::format("{}-worker-{}.log", name, w), worker_uri));
    std::vector<std::string> run_argv = {explica, "run", toml.string(), "--distributed", "--domain", std::to_string(domain),
                                     "--min-workers", std::to_string(workers), "--force", "--only", "problems", "--only",
                                     "solve", "--only", "synthesize", "--out", out.string()};
    if (shard > 0) run_argv.insert(run_argv.end(), {"--shard-size", std::to_string(shard)});
    const int code = wait_for(spawn(prefixed(coordinator_prefix, run_argv), dir / (name + ".log"), coordinator_uri));
    Cpu& c = cpu[name];
    c.coordinator = last_cpu_seconds;
    if (slurm) {
      // The tasks' CPU seconds from /proc before they are cancelled (they are not children here).
      for (int w = 0; w < workers; ++w)
        c.workers.push_back(cpu_seconds_of(worker_pid(dir / fmt::format("{}-worker-{}.log", name, w))));
      std::string nodes = explica::test::slurm_command(cluster, "squeue -h -o %N -j " + job).output;
      nodes.erase(nodes.find_last_not_of(" \n") + 1);
      slurm_jobs[name] = fmt::format("Slurm job {} on node(s) {}", job, nodes);
      explica::test::slurm_command(cluster, "scancel " + job);
      const std::string live = "squeue -h -t PENDING,RUNNING,CONFIGURING,COMPLETING -j " + job;
      for (int i = 0; i < 150 && !explica::test::slurm_command(cluster, live).output.empty(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    for (pid_t pid : pids) ::kill(pid, SIGTERM);
    for (pid_t pid : pids) {
      wait_for(pid);
      c.workers.push_back(last_cpu_seconds);
    }
    if (code != 0) {
      fmt::print(stderr, "the distributed run {} failed: see {}\n", name, (dir / (name + ".log")).string());
      hosts.reset();  // the namespaces go with a failed run too
      std::exit(1);
    }
    return manifest_steps(out);
  };
  const auto one = distributed(1, shard_size, "dist-1");
  const auto two = distributed(2, shard_size, "dist-2");

  bool same = true;
  fmt::print("\n{:<12} {:>8} {:>11} {:>11} {:>11} {:>9} {:>10}\n", "step", "records", "local s", "1 worker s",
             "2 workers s", "speed-up", "dist/local");
  for (const std::string id : {"solve", "synthesize"}) {
    const Step& l = reference.at(id);
    const Step& a = one.at(id);
    const Step& b = two.at(id);
    same = same && a.hash == l.hash && b.hash == l.hash;
    fmt::print("{:<12} {:>8} {:>11.2f} {:>11.2f} {:>11.2f} {:>8.2f}x {:>9.1f}%\n", id, l.records, l.seconds, a.seconds,
               b.seconds, a.seconds / b.seconds, 100.0 * (a.seconds / l.seconds - 1.0));
    fmt::print("{:<12} records/s: local {:.1f}, 1 worker {:.1f}, 2 workers {:.1f} (over DDS)\n", "", l.records / l.seconds,
               a.records / a.seconds, b.records / b.seconds);
    // What serialises workers shows as time a worker spends without a shard while the step runs
    // (waiting for one to be handed out); a loaded machine stretches the shards, not this gap.
    std::string idle;
    for (const auto& [name, step] : {std::pair{std::string("dist-1"), a}, std::pair{std::string("dist-2"), b}})
      for (std::size_t w = 0; w < cpu.at(name).workers.size(); ++w) {
        const double busy = shard_seconds(dir / fmt::format("{}-worker-{}.log", name, w), id);
        idle += fmt::format("{}{} worker {}: {:.0f} ms ({:.1f}%)", idle.empty() ? "" : ", ", name, w,
                            1000.0 * (step.seconds - busy), 100.0 * (1.0 - busy / step.seconds));
      }
    fmt::print("{:<12} worker idle during the step: {}\n", "", idle);
  }
  fmt::print("\nCPU s (problems, solve and synthesize): local run {:.2f}\n", local_cpu);
  for (const std::string name : {"dist-1", "dist-2"}) {
    const Cpu& c = cpu.at(name);
    std::string workers;
    for (double w : c.workers) workers += fmt::format("{}{:.2f}", workers.empty() ? "" : ", ", w);
    fmt::print("  {} worker(s): coordinator {:.2f}, worker(s) {}; all {:.2f} ({:+.1f}% over local){}\n",
               c.workers.size(), c.coordinator, workers, c.total(), 100.0 * (c.total() / local_cpu - 1.0),
               slurm_jobs.count(name) ? "; " + slurm_jobs.at(name) : std::string());
  }
  if (overhead) {
    // The same three steps in shards of 1 record and in one shard each: the difference in
    // worker CPU per extra shard is what a shard costs beside its records.
    const auto fine = distributed(1, 1, "shards-of-1");
    const auto coarse = distributed(1, problems, "one-shard");
    for (const auto* m : {&fine, &coarse})
      for (const std::string id : {"solve", "synthesize"}) same = same && m->at(id).hash == reference.at(id).hash;
    const double extra_shards = 3.0 * (problems - 1);
    const Cpu& f = cpu.at("shards-of-1");
    const Cpu& g = cpu.at("one-shard");
    fmt::print("per shard beside its records: worker {:.2f} ms CPU, coordinator {:.2f} ms CPU ({} vs 3 shards)\n",
               1000.0 * (f.workers.at(0) - g.workers.at(0)) / extra_shards,
               1000.0 * (f.coordinator - g.coordinator) / extra_shards, 3 * problems);
    // What a shard adds to the worker's stage thread, the path the step's wall time follows
    // (the worker writes a shard's inputs and publishes its result on another thread): the
    // seconds its log gives the shards, in shards of 1 against one shard.
    std::string path;
    for (const std::string id : {"solve", "synthesize"}) {
      const double fine_s = shard_seconds(dir / "shards-of-1-worker-0.log", id);
      const double coarse_s = shard_seconds(dir / "one-shard-worker-0.log", id);
      path += fmt::format("{}{} {:.2f} ms", path.empty() ? "" : ", ", id, 1000.0 * (fine_s - coarse_s) / (problems - 1));
    }
    fmt::print("per shard on the worker's stage thread (wall): {}\n", path);
  }
  fmt::print("\ngoals: speed-up of 2 workers over 1 >= 1.8x; --distributed with 1 worker <= 10% slower than local\n");
  fmt::print("outputs equal to the local run's: {}\n", same ? "yes" : "NO");
  hosts.reset();
  if (slurm) explica::test::stop_slurm_cluster(cluster);
  if (!keep) fs::remove_all(dir);
  return same ? 0 : 1;
}
