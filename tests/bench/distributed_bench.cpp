// Distributed-run benchmark (issue 16, item 5): solve (FF) and synthesize (FF-EXPD) of a few
// hundred rover problems, run
//   local      `explica run` with every stage at threads = 1
//   dist-1     `explica run --distributed` with one `explica worker --threads 1`
//   dist-2     the same with two workers
// on loopback (explica's default Cyclone config), and prints per step wall seconds (the
// manifest's), records/s, the speed-up of two workers over one (goal >= 1.8x on a 2-core
// machine) and the cost of --distributed with one worker against the local one-thread run
// (goal <= 10 % slower).  Each run's outputs are checked equal to the local run's (content
// hashes).  The model synthesize uses is trained once, by the local run, and copied.
//
//   distributed_bench [--problems N (300)] [--shard-size R (20)] [--max-evaluations E (20000)]
//                     [--domain D (pid-derived)] [--work DIR (a temporary folder)]
//
// On a shared machine: compare ratios, and read the figures as measured under that load.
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
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"distributed_bench: solve and synthesize over explica workers vs a local run"};
  int problems = 300, shard_size = 20, max_evaluations = 20000;
  int domain = 100 + ::getpid() % 120;
  std::string work;
  app.add_option("--problems", problems, "rover problems solved and synthesized");
  app.add_option("--shard-size", shard_size, "records per shard");
  app.add_option("--max-evaluations", max_evaluations, "synthesize's evaluation limit per problem");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--work", work, "working folder (kept)");
  CLI11_PARSE(app, argc, argv);
  const bool keep = !work.empty();
  const fs::path dir = keep ? fs::path(work) : fs::temp_directory_path() / fmt::format("explica-dbench-{}", ::getpid());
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
  fmt::print("distributed_bench: {} rover problems, shard size {}, synthesize max_evaluations {}, domain {}, in {}\n",
             problems, shard_size, max_evaluations, domain, dir.string());
  std::fflush(stdout);
  const fs::path local = dir / "local";
  if (wait_for(spawn({explica, "run", toml.string(), "--out", local.string()}, dir / "local.log")) != 0) {
    fmt::print(stderr, "the local run failed: see {}\n", (dir / "local.log").string());
    return 1;
  }
  fmt::print("local run: CPU s {:.2f} (every step, training included)\n", last_cpu_seconds);
  std::fflush(stdout);
  const auto reference = manifest_steps(local);

  // A distributed run with `workers` workers: the other outputs are the local run's (copied), so
  // only problems (generate), solve and synthesize run, forced.  The first of them absorbs the
  // wait for the workers' discovery (--min-workers), so solve's and synthesize's seconds do not.
  auto distributed = [&](int workers) {
    const fs::path out = dir / fmt::format("dist-{}", workers);
    fs::remove_all(out);
    fs::copy(local, out, fs::copy_options::recursive);
    std::vector<pid_t> pids;
    for (int w = 0; w < workers; ++w)
      pids.push_back(spawn({explica, "worker", "--domain", std::to_string(domain), "--threads", "1", "--name",
                            fmt::format("bench{}", w)},
                           dir / fmt::format("worker-{}-{}.log", workers, w)));
    const int code = wait_for(spawn({explica, "run", toml.string(), "--distributed", "--domain", std::to_string(domain),
                                     "--min-workers", std::to_string(workers), "--shard-size", std::to_string(shard_size),
                                     "--force", "--only", "problems", "--only", "solve", "--only", "synthesize", "--out",
                                     out.string()},
                                    dir / fmt::format("dist-{}.log", workers)));
    const double coordinator_cpu = last_cpu_seconds;
    for (pid_t pid : pids) ::kill(pid, SIGTERM);
    std::string worker_cpu;
    for (pid_t pid : pids) {
      wait_for(pid);
      worker_cpu += fmt::format("{}{:.2f}", worker_cpu.empty() ? "" : ", ", last_cpu_seconds);
    }
    fmt::print("{} worker(s): CPU s of the coordinator {:.2f}, of the worker(s) {}\n", workers, coordinator_cpu,
               worker_cpu);
    std::fflush(stdout);
    if (code != 0) {
      fmt::print(stderr, "the distributed run with {} worker(s) failed: see {}\n", workers,
                 (dir / fmt::format("dist-{}.log", workers)).string());
      std::exit(1);
    }
    return manifest_steps(out);
  };
  const auto one = distributed(1);
  const auto two = distributed(2);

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
  }
  fmt::print("\ngoals: speed-up of 2 workers over 1 >= 1.8x; --distributed with 1 worker <= 10% slower than local\n");
  fmt::print("outputs equal to the local run's: {}\n", same ? "yes" : "NO");
  if (!keep) fs::remove_all(dir);
  return same ? 0 : 1;
}
