// `explica train` on a featurized rover corpus, end to end (reading the records included), against
// CRFsuite's anchors, and the thread speed-up (issue 26 items 1 and 2).  Each run is its own
// `explica train` process, measured with wait4: CPU seconds (user + sys, all threads), peak RSS,
// wall seconds; the models of every thread count must be the same bytes (checked here).
//
//   build/tests/bench/train_bench --corpus FILE [--threads 1 --threads 2] [--max-iterations N]
//                                 [--crfsuite BIN --crfsuite-corpus TXT] [--out DIR]
//
// FILE is pipelines/scale.toml's train_features records (15,000 samples: `explica run
// pipelines/scale.toml --only train_features --set train_problems.count=1500`, or
// tests/bench/scale_bench.sh --samples 15000); TXT its CRFsuite export (build/tests/bench/
// crfsuite_export FILE > TXT).  The parameters are the issue's: c2 = 1, possible transitions and
// START/END off, at most 100 iterations (79 needed on the 15,000-sample corpus).
//
// Anchors, CRFsuite 0.12.2 (chokkan/crfsuite a2a1547, -O3 -ffast-math -msse2) on the 15,000-sample
// corpus, on this kind of machine (2 cores, idle: load average 0.9): 79 iterations, objective
// 805.144, 40.0 CPU s, 258 MB peak RSS.  Goals: <= 0.4x both, and two threads >= 1.8x one in wall
// time.  With --crfsuite, CRFsuite is also run here, in the same minute (its figures then are the
// ones to compare with on a busy machine).  Wall time and the speed-up mean something only on an
// otherwise idle machine: the load average is printed before and after.
#include <fmt/core.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/bench/bench_command_line.hpp"

namespace {

constexpr double kCrfsuiteCpuSeconds = 40.0;
constexpr double kCrfsuiteRssMb = 258.0;

struct Run {
  bool ok = false;
  double cpu = 0, wall = 0, rss_mb = 0;
};

Run run_process(const std::vector<std::string>& argv, const std::string& log) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::fflush(stdout);  // else the child would write what is buffered again
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* out = std::freopen(log.c_str(), "w", stdout);
    if (out) dup2(fileno(stdout), STDERR_FILENO);
    execv(args[0], args.data());
    _exit(127);
  }
  Run r;
  if (pid < 0) return r;
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) return r;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.cpu = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
          1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  r.rss_mb = double(usage.ru_maxrss) / 1024.0;
  r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return r;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The last line of an `explica train` log that says how training ended.
std::string outcome(const std::string& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find("iterations, objective") != std::string::npos || line.find("iteration ") == 0) last = line;
  return last;
}

}  // namespace

int main(int argc, char** argv) {
  std::string corpus, crfsuite, crfsuite_corpus, out = "/tmp/explica_train_bench";
  std::vector<unsigned> threads;
  int max_iterations = 100;
  CLI::App app{
      "explica train on a featurized corpus, end to end, each thread count its own process (CPU s, peak RSS, wall "
      "s), against CRFsuite's anchors (15,000-sample rover corpus: 40.0 CPU s, 258 MB; goal <= 0.4x) and the "
      "thread speed-up (goal >= 1.8x on 2 threads); checks that every thread count writes the same model bytes.",
      "train_bench"};
  app.add_option("--corpus", corpus, "FeatureSequence records (pipelines/scale.toml's train_features)")->required();
  app.add_option("--threads", threads, "thread counts to run, in order (repeatable; default 1 and 2)")
      ->check(explica::bench::at_least(1u));
  app.add_option("--max-iterations", max_iterations, "max_iterations for both tools")
      ->check(explica::bench::at_least(1))
      ->capture_default_str();
  app.add_option("--crfsuite", crfsuite, "a crfsuite binary: also run `crfsuite learn` on --crfsuite-corpus");
  app.add_option("--crfsuite-corpus", crfsuite_corpus, "the corpus as CRFsuite text (build/tests/bench/crfsuite_export)");
  app.add_option("--out", out, "folder for the models and logs")->capture_default_str();
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  if (threads.empty()) threads = {1, 2};
  if (!std::filesystem::is_regular_file(corpus)) {
    fmt::print(stderr, "train_bench: no corpus at {} (see --help for how to make one)\n", corpus);
    return explica::bench::kExitBadUsage;
  }
  if (!crfsuite.empty() && crfsuite_corpus.empty()) {
    fmt::print(stderr, "train_bench: --crfsuite needs --crfsuite-corpus\n");
    return explica::bench::kExitBadUsage;
  }
  std::filesystem::create_directories(out);
  fmt::print("train_bench: {}, {} cores, load average {} at start\n", corpus, sysconf(_SC_NPROCESSORS_ONLN),
             load_average());
  double crfsuite_cpu = kCrfsuiteCpuSeconds, crfsuite_rss = kCrfsuiteRssMb;
  const char* anchor = "anchor";
  if (!crfsuite.empty()) {
    const std::string log = out + "/crfsuite.log";
    const Run r = run_process({crfsuite, "learn", "-p", "c2=1", "-p", fmt::format("max_iterations={}", max_iterations),
                               "-m", out + "/crfsuite.model", crfsuite_corpus},
                              log);
    if (!r.ok) {
      fmt::print(stderr, "train_bench: crfsuite failed, see {}\n", log);
      return 1;
    }
    fmt::print("CRFsuite here:     {:6.1f} CPU s  {:6.1f} MB  {:6.1f} wall s  (anchor {:.1f} CPU s, {:.0f} MB)\n", r.cpu,
               r.rss_mb, r.wall, kCrfsuiteCpuSeconds, kCrfsuiteRssMb);
    crfsuite_cpu = r.cpu;
    crfsuite_rss = r.rss_mb;
    anchor = "CRFsuite here";
  }
  std::vector<Run> runs;
  std::string first_model;
  bool same = true;
  for (const unsigned n : threads) {
    const std::string model = fmt::format("{}/explica-{}.rec", out, n), log = fmt::format("{}/explica-{}.log", out, n);
    std::filesystem::remove(model);
    const Run r = run_process({EXPLICA_BINARY, "train", "--format", "records", corpus, "-o", model, "-p", "c2=1", "-p",
                               "feature.possible_transitions=0", "-p", "feature.start_end=0", "-p",
                               fmt::format("max_iterations={}", max_iterations), "--threads", std::to_string(n)},
                              log);
    if (!r.ok) {
      fmt::print(stderr, "train_bench: explica train --threads {} failed, see {}\n", n, log);
      return 1;
    }
    runs.push_back(r);
    fmt::print("explica {} thread{}: {:6.1f} CPU s  {:6.1f} MB  {:6.1f} wall s  ({:.2f}x and {:.2f}x {}'s CPU s and "
               "RSS; goal <= 0.4x)  {}\n",
               n, n == 1 ? " " : "s", r.cpu, r.rss_mb, r.wall, r.cpu / crfsuite_cpu, r.rss_mb / crfsuite_rss, anchor,
               outcome(log));
    const std::string bytes = contents(model);
    if (first_model.empty()) first_model = bytes;
    else if (bytes != first_model) same = false;
  }
  for (std::size_t i = 1; i < runs.size(); ++i)
    fmt::print("speed-up, {} threads vs {}: {:.2f}x wall (goal >= 1.8x for 2 vs 1; idle machine only)\n", threads[i],
               threads[0], runs[0].wall / runs[i].wall);
  fmt::print("models of every thread count: {}\n", same ? "the same bytes" : "DIFFERENT BYTES");
  fmt::print("load average {} at the end\n", load_average());
  return same ? 0 : 1;
}
