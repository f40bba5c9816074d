// Planner benchmark: per task of blocks, rovers, gripper and elevators, for the FF, GBFS and A*
// configurations: wall time, expansions, evaluations, evaluations/s, plan length and cost, with
// the anchor figures beside them, then coverage per domain.  The anchors are constants below:
// FF 2.3 (enforced hill climbing + helpful actions) and Fast Downward (aibasel/downward 5ea8024:
// GBFS h_FF with preferred operators, A* LM-cut), 60 s limit, plans checked by VAL, measured on
// this kind of machine (2 cores, Debian 12).
// A* rows also give CPU seconds and expansions per CPU second, the task's peak RSS (getrusage
// ru_maxrss, reset before each task through /proc/self/clear_refs) and the registry's bytes per
// stored state, beside Fast Downward's on blocks 10-0 (issue 17).
//
//   planner_bench [--data DIR (datasets/ipc)] [--time-limit S (60)] [--config ff|gbfs|astar (all)]
//                 [--domain blocks|rovers|gripper|elevators (all)] [--task probBLOCKS-10-0.pddl (all)]
//                 [--process-runs N (15)]
//
// --data is a folder of IPC tasks laid out as datasets/ipc/ (DOMAIN/domain.pddl, DOMAIN/PROBLEM.pddl);
// the tasks this benchmark runs are committed there.
//
// Times are wall seconds inside the process (grounding + search), on a shared machine: compare
// ratios and coverage, not single times.  Every plan is checked by the validator.  Then the
// first task of each domain is solved by whole `explica plan` processes, --process-runs times
// each, to report process wall time (parse, ground, search, write the plan, exit) against the
// issue's goal of 0.05 s and the anchors (FF 2.3 0.06-0.2 s, Fast Downward 0.35 s).
#include <fcntl.h>
#include <fmt/core.h>
#include <malloc.h>
#include <sys/ptrace.h>
#include <unistd.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "planner/planner.hpp"
#include "planner/search/astar_memory.hpp"
#include "planner/validator.hpp"
#include "tests/bench/bench_command_line.hpp"

namespace {

using namespace explica::planner;

struct Domain {
  std::string name, dir;
  std::vector<std::string> problems;
  std::map<std::string, std::string> anchor_coverage;  // config -> "11/12 (FF 2.3)"
};

std::vector<Domain> domains() {
  Domain blocks{"blocks", "blocks", {}, {{"ff", "FF 2.3 11/12"}, {"gbfs", "FD GBFS 12/12"}, {"astar", "FD A* LM-cut 9/12"}}};
  for (int i = 4; i <= 15; ++i) blocks.problems.push_back("probBLOCKS-" + std::to_string(i) + "-0.pddl");
  Domain rovers{"rovers", "rovers", {}, {{"ff", "FF 2.3 10/10"}, {"gbfs", "FD GBFS 10/10"}, {"astar", "FD A* LM-cut 5/10"}}};
  for (int i = 1; i <= 10; ++i) rovers.problems.push_back(fmt::format("p{:02d}.pddl", i));
  Domain gripper{"gripper", "gripper", {}, {{"ff", "FF 2.3 10/10"}, {"gbfs", "FD GBFS 10/10"}, {"astar", "FD A* LM-cut 6/10"}}};
  for (int i = 1; i <= 10; ++i) gripper.problems.push_back(fmt::format("prob{:02d}.pddl", i));
  Domain elevators{"elevators", "elevators-opt08-strips", {},
                   {{"ff", "FF 2.3 0/5 (no costs)"}, {"gbfs", "FD GBFS 5/5"}, {"astar", "FD A* LM-cut 5/5"}}};
  for (int i = 1; i <= 5; ++i) elevators.problems.push_back(fmt::format("p{:02d}.pddl", i));
  return {blocks, rovers, gripper, elevators};
}

// Optimal costs: Fast Downward A* LM-cut (aibasel/downward 5ea8024), agreeing with the published ones.
const std::map<std::string, int> kOptimal = {
    {"blocks/probBLOCKS-4-0.pddl", 6},   {"blocks/probBLOCKS-5-0.pddl", 12},  {"blocks/probBLOCKS-6-0.pddl", 12},
    {"blocks/probBLOCKS-7-0.pddl", 20},  {"blocks/probBLOCKS-8-0.pddl", 18},  {"blocks/probBLOCKS-9-0.pddl", 30},
    {"blocks/probBLOCKS-10-0.pddl", 34}, {"blocks/probBLOCKS-11-0.pddl", 32}, {"blocks/probBLOCKS-12-0.pddl", 34},
    {"rovers/p01.pddl", 10},             {"rovers/p02.pddl", 8},              {"rovers/p03.pddl", 11},
    {"rovers/p04.pddl", 8},              {"rovers/p05.pddl", 22},             {"gripper/prob01.pddl", 11},
    {"gripper/prob02.pddl", 17},         {"gripper/prob03.pddl", 23},         {"gripper/prob04.pddl", 29},
    {"gripper/prob05.pddl", 35},         {"gripper/prob06.pddl", 41},         {"elevators/p01.pddl", 42},
    {"elevators/p02.pddl", 26},          {"elevators/p03.pddl", 55},          {"elevators/p04.pddl", 40},
    {"elevators/p05.pddl", 55}};

// Fast Downward (aibasel/downward 5ea8024, `astar(lmcut())`) on blocks 10-0, measured on the idle
// 2-core machine of issue 17 beside explica: 38.8 s, 248,336 expansions (6.5 k/s), 34 MB peak RSS.
constexpr double kFdBlocks10PeakMb = 34;
constexpr double kFdBlocks10ExpansionsPerSecond = 248336 / 38.8;

// Fast Downward's A* LM-cut on every task of the optimal set (issue 32 item 3): the search
// process `downward --search "astar(lmcut())" < output.sas` of the minimal build of the same
// commit, after its translator; peak RSS (GNU time's maximum resident set size, the whole
// process), expansions, and wall seconds measured at load ~2-3 (so upper bounds).  The
// translator is a Python process of its own before it (not counted here: the comparison is
// with FD's search process alone, the stricter one).
struct FdAnchor {
  double seconds, peak_rss_mb;
  std::uint64_t expansions;
};
const std::map<std::string, FdAnchor> kFdAstar = {
    {"blocks/probBLOCKS-4-0.pddl", {0.01, 4776 / 1024.0, 7}},     {"blocks/probBLOCKS-5-0.pddl", {0.01, 4864 / 1024.0, 21}},
    {"blocks/probBLOCKS-6-0.pddl", {0.01, 5048 / 1024.0, 17}},    {"blocks/probBLOCKS-7-0.pddl", {0.01, 4992 / 1024.0, 71}},
    {"blocks/probBLOCKS-8-0.pddl", {0.02, 4976 / 1024.0, 153}},   {"blocks/probBLOCKS-9-0.pddl", {0.83, 6252 / 1024.0, 13430}},
    {"blocks/probBLOCKS-10-0.pddl", {20.98, 31032 / 1024.0, 248336}},
    {"blocks/probBLOCKS-11-0.pddl", {9.38, 12100 / 1024.0, 65767}},
    {"blocks/probBLOCKS-12-0.pddl", {12.82, 12096 / 1024.0, 61800}},
    {"rovers/p01.pddl", {0.01, 4800 / 1024.0, 30}},               {"rovers/p02.pddl", {0.01, 4904 / 1024.0, 10}},
    {"rovers/p03.pddl", {0.02, 4940 / 1024.0, 38}},               {"rovers/p04.pddl", {0.01, 4800 / 1024.0, 9}},
    {"rovers/p05.pddl", {2.41, 16336 / 1024.0, 71532}},           {"gripper/prob01.pddl", {0.02, 4748 / 1024.0, 107}},
    {"gripper/prob02.pddl", {0.02, 4876 / 1024.0, 1338}},         {"gripper/prob03.pddl", {0.08, 5424 / 1024.0, 10537}},
    {"gripper/prob04.pddl", {0.55, 7564 / 1024.0, 66176}},        {"gripper/prob05.pddl", {4.02, 19556 / 1024.0, 372615}},
    {"gripper/prob06.pddl", {24.14, 102408 / 1024.0, 1975750}},   {"elevators/p01.pddl", {0.06, 5388 / 1024.0, 460}},
    {"elevators/p02.pddl", {0.02, 5068 / 1024.0, 56}},            {"elevators/p03.pddl", {0.67, 6472 / 1024.0, 4225}},
    {"elevators/p04.pddl", {1.32, 7464 / 1024.0, 4880}},          {"elevators/p05.pddl", {9.02, 19196 / 1024.0, 44196}}};

// Returns freed memory to the system and restarts the peak-RSS count at the current RSS (Linux 4.0+:
// writing 5 to /proc/self/clear_refs resets the high-water mark that ru_maxrss reports).
void reset_peak_rss() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// User + system CPU seconds of this process so far: on a shared machine a steadier clock than wall time.
double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
}

// One whole `explica plan DOMAIN PROBLEM ARGS... -o PLAN` process, the plan written into a
// scratch folder (never -o /dev/null: an output is replaced by a rename, and as root that
// replaced the device).  Its wall and CPU seconds and peak RSS (its own VmHWM, vmhwm_mb).
struct ProcessRun {
  bool ok = false;
  double wall = 0, cpu = 0, peak_rss_mb = 0;
};

// The scratch folder of the plan files, removed at exit.
struct Scratch {
  std::string dir = (std::filesystem::temp_directory_path() / ("planner_bench-" + std::to_string(::getpid()))).string();
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
};

// The child's own peak RSS: VmHWM of /proc/PID/status, read while ptrace holds it at its exit.
// Not the child's ru_maxrss, which also counts the address space it left at exec: a child of
// posix_spawn (vfork) reports this benchmark's own peak there, and one of fork its copy of it.
double vmhwm_mb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  return 0;
}

ProcessRun run_explica_plan(const std::string& domain, const std::string& problem, const std::vector<std::string>& extra) {
  static const Scratch scratch_folder;
  const std::string& scratch = scratch_folder.dir;
  std::vector<std::string> args = {EXPLICA_BINARY, "plan", domain, problem, "-o", scratch + "/plan"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ProcessRun run;
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return run;
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::ptrace(PTRACE_TRACEME, 0, nullptr, nullptr);
    ::execv(EXPLICA_BINARY, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);  // stopped at its exec
  if (!WIFSTOPPED(status)) return run;
  ::ptrace(PTRACE_SETOPTIONS, pid, nullptr, reinterpret_cast<void*>(PTRACE_O_TRACEEXIT | PTRACE_O_EXITKILL));
  ::ptrace(PTRACE_CONT, pid, nullptr, nullptr);
  rusage usage{};
  for (;;) {
    if (::wait4(pid, &status, 0, &usage) < 0) return run;
    if (WIFEXITED(status) || WIFSIGNALED(status)) break;
    if (WIFSTOPPED(status) && status >> 8 == (SIGTRAP | (PTRACE_EVENT_EXIT << 8))) {
      run.peak_rss_mb = vmhwm_mb(pid);
      ::ptrace(PTRACE_CONT, pid, nullptr, nullptr);
    } else if (WIFSTOPPED(status)) {
      ::ptrace(PTRACE_CONT, pid, nullptr, reinterpret_cast<void*>(static_cast<long>(WSTOPSIG(status))));
    }
  }
  run.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
            static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
  run.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::filesystem::remove(scratch + "/plan");
  return run;
}

}  // namespace

// The A* task as a whole `explica plan --search astar` process against Fast Downward's search
// process (kFdAstar): CPU seconds, peak RSS and their ratios; the RSS ratio is issue 32's goal
// (<= 1 on every task of the optimal set), collected for the summary.
void print_astar_process_row(const std::string& dir, const std::string& problem, const std::string& key,
                             std::uint64_t expansions, double time_limit, std::vector<double>& rss_ratios) {
  const ProcessRun run = run_explica_plan(dir + "/domain.pddl", dir + "/" + problem,
                                          {"--search", "astar", "--time-limit", fmt::format("{}", time_limit)});
  const auto fd = kFdAstar.find(key);
  if (!run.ok) {
    fmt::print("       process: FAILED (explica plan --search astar did not exit 0)\n");
    return;
  }
  fmt::print("       process: cpu {:.2f} s, peak RSS {:.1f} MB", run.cpu, run.peak_rss_mb);
  if (fd != kFdAstar.end()) {
    const double ratio = run.peak_rss_mb / fd->second.peak_rss_mb;
    rss_ratios.push_back(ratio);
    fmt::print("; FD: {:.2f} s, {:.1f} MB, {} expansions -> RSS {:.2f}x (goal <= 1), time {:.2f}x, expansions {:.2f}x",
               fd->second.seconds, fd->second.peak_rss_mb, fd->second.expansions, ratio,
               fd->second.seconds > 0 ? run.cpu / fd->second.seconds : 0.0,
               static_cast<double>(expansions) / static_cast<double>(fd->second.expansions));
  }
  fmt::print("\n");
}

int main(int argc, char** argv) {
  double time_limit = 60;
  std::string only_config, only_domain, only_task;
  int process_runs = 15;
  std::string data = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc";
  CLI::App app{
      "Planner benchmark: per task of blocks, rovers, gripper and elevators, for the FF, GBFS and A* "
      "configurations: wall time, expansions, evaluations, evaluations/s, plan length and cost, with the anchor "
      "figures beside them, then coverage per domain. Times are wall seconds inside the process (grounding + "
      "search) on a shared machine: compare ratios and coverage, not single times. Every plan is checked by the "
      "validator. Then the first task of each domain is solved by whole `explica plan` processes, --process-runs "
      "times each, to report process wall time against the goal of 0.05 s and the anchors (FF 2.3 0.06-0.2 s, "
      "Fast Downward 0.35 s).",
      "planner_bench"};
  app.add_option("--time-limit", time_limit, "search time limit per task, in seconds")->capture_default_str();
  app.add_option("--config", only_config, "only this configuration (default: all)")
      ->check(CLI::IsMember({"ff", "gbfs", "astar"}));
  app.add_option("--domain", only_domain, "only this domain (default: all)")
      ->check(CLI::IsMember({"blocks", "rovers", "gripper", "elevators"}));
  app.add_option("--task", only_task, "only this problem file, e.g. probBLOCKS-10-0.pddl (default: all)");
  app.add_option("--process-runs", process_runs, "`explica plan` processes per domain (0: skip that table)")
      ->check(explica::bench::at_least(0))
      ->capture_default_str();
  explica::bench::add_data_option(app, data, "folder of IPC tasks (DOMAIN/domain.pddl, DOMAIN/PROBLEM.pddl)");
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  std::vector<std::string> files;
  for (const auto& d : domains()) {
    files.push_back(d.dir + "/domain.pddl");
    for (const auto& p : d.problems) files.push_back(d.dir + "/" + p);
  }
  if (const auto code = explica::bench::missing_data(
          "planner_bench", data, files,
          "copy the task from the Fast Downward benchmark collection (aibasel/downward-benchmarks) into that folder"))
    return *code;
  const std::string ipc = data + "/";
  fmt::print("Anchors: FF 2.3 0.06-0.2 s per small task, FD 0.35 s; FD A* LM-cut blocks 10-0: 248,336 expansions in 42 s "
             "(5,913 expansions/s)\n"
             "Issue 17 (idle machine): FD 5ea8024 A* LM-cut blocks 10-0: 38.8 s, 248,336 expansions ({:.0f}/s), {:.0f} MB "
             "peak RSS; goal: peak RSS <= FD's, expansions/s >= 1.5x FD's\n\n",
             kFdBlocks10ExpansionsPerSecond, kFdBlocks10PeakMb);
  fmt::print("{:<6} {:<10} {:<22} {:>8} {:>9} {:>10} {:>11} {:>11} {:>6} {:>6} {:>8} {:>6}\n", "config", "domain", "task",
             "status", "wall s", "expansions", "evaluations", "eval/s", "length", "cost", "optimal", "valid");
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> coverage;
  std::vector<double> fd_rss_ratios;  // A* process peak RSS / FD's, per task with an anchor
  for (std::string config : {"ff", "gbfs", "astar"}) {
    if (!only_config.empty() && config != only_config) continue;
    for (const auto& d : domains()) {
      if (!only_domain.empty() && d.name != only_domain) continue;
      for (const auto& p : d.problems) {
        if (!only_task.empty() && p != only_task) continue;
        reset_peak_rss();
        const double cpu_start = cpu_seconds();
        const auto start = std::chrono::steady_clock::now();
        Task task = load_task_files(ipc + d.dir + "/domain.pddl", ipc + d.dir + "/" + p);
        PlannerConfig c;
        c.search = config;
        c.limits.time_seconds = time_limit;
        // A* as solve_task runs it (LM-cut), through the overload that also reports its tables' memory.
        AstarMemory memory;
        SearchResult r;
        if (config == "astar") {
          auto lmcut = make_evaluator("lmcut", task);
          r = astar(task, *lmcut, AstarOptions{c.limits}, memory);
        } else {
          r = solve_task(task, c);
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        bool solved = r.status == SearchStatus::solved;
        bool valid = solved && validate_plan(task, operator_names(task, r.plan)).valid;
        auto opt = kOptimal.find(d.name + "/" + p);
        auto& cov = coverage[{config, d.name}];
        cov.first += valid ? 1 : 0;
        cov.second += 1;
        fmt::print("{:<6} {:<10} {:<22} {:>8} {:>9.3f} {:>10} {:>11} {:>11.0f} {:>6} {:>6} {:>8} {:>6}\n", config, d.name, p,
                   to_string(r.status), wall, r.counters.expansions, r.counters.evaluations,
                   r.counters.wall_seconds > 0 ? static_cast<double>(r.counters.evaluations) / r.counters.wall_seconds : 0.0,
                   solved ? std::to_string(r.plan.size()) : "-", solved ? std::to_string(r.cost) : "-",
                   opt == kOptimal.end() ? "-" : std::to_string(opt->second), solved ? (valid ? "yes" : "NO") : "-");
        if (config == "astar") {
          // Per CPU second of the task (grounding included): FD's anchor was measured on an idle machine,
          // where its wall and CPU seconds agree.
          const double cpu = cpu_seconds() - cpu_start;
          const double exp_s = cpu > 0 ? static_cast<double>(r.counters.expansions) / cpu : 0.0;
          const double rss = peak_rss_mb();
          fmt::print("       cpu {:.1f} s, expansions per cpu s {:.0f}, peak RSS {:.1f} MB, states {}, registry {:.1f} bytes/state, search tables "
                     "{:.1f} bytes/state",
                     cpu, exp_s, rss, memory.states,
                     memory.states ? static_cast<double>(memory.registry_bytes) / static_cast<double>(memory.states) : 0.0,
                     memory.states ? static_cast<double>(memory.search_bytes) / static_cast<double>(memory.states) : 0.0);
          if (d.name == "blocks" && p == "probBLOCKS-10-0.pddl")
            fmt::print("; vs FD: peak RSS {:.2f}x (goal <= 1), expansions/s {:.2f}x (goal >= 1.5)", rss / kFdBlocks10PeakMb,
                       exp_s / kFdBlocks10ExpansionsPerSecond);
          fmt::print("\n");
          print_astar_process_row(ipc + d.dir, p, d.name + "/" + p, r.counters.expansions, time_limit, fd_rss_ratios);
        }
        std::fflush(stdout);
      }
    }
  }
  fmt::print("\nCoverage within {} s (ours vs anchor):\n", time_limit);
  for (const auto& d : domains())
    for (std::string config : {"ff", "gbfs", "astar"}) {
      auto it = coverage.find({config, d.name});
      if (it == coverage.end()) continue;
      fmt::print("  {:<6} {:<10} {:>2}/{:<2}   anchor {}\n", config, d.name, it->second.first, it->second.second,
                 d.anchor_coverage.at(config));
    }
  if (!fd_rss_ratios.empty()) {
    const auto worst = std::max_element(fd_rss_ratios.begin(), fd_rss_ratios.end());
    fmt::print("\nA* processes against Fast Downward's search process: peak RSS ratio at most {:.2f} over {} tasks "
               "(goal <= 1 on every task): {}\n",
               *worst, fd_rss_ratios.size(), *worst <= 1.0 ? "met" : "NOT met");
  }
  if (process_runs > 0) {
    fmt::print("\nWhole `explica plan` processes (default FF configuration), {} runs each: wall s median / min "
               "(goal < 0.05; FF 2.3 0.06-0.2, Fast Downward 0.35)\n",
               process_runs);
    for (const auto& d : domains()) {
      if (!only_domain.empty() && d.name != only_domain) continue;
      std::vector<double> walls;
      for (int run = 0; run < process_runs; ++run) {
        const ProcessRun r = run_explica_plan(ipc + d.dir + "/domain.pddl", ipc + d.dir + "/" + d.problems.front(), {});
        walls.push_back(r.ok ? r.wall : -1);
      }
      std::sort(walls.begin(), walls.end());
      if (walls.front() < 0) {
        fmt::print("  {:<10} {:<22} FAILED (explica plan did not exit 0)\n", d.name, d.problems.front());
        continue;
      }
      fmt::print("  {:<10} {:<22} {:.3f} / {:.3f}\n", d.name, d.problems.front(), walls[walls.size() / 2], walls.front());
    }
  }
  return 0;
}
