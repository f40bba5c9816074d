// Planner benchmark: per task of blocks, rovers, gripper and elevators, for the FF, GBFS and A*
// configurations: wall time, expansions, evaluations, evaluations/s, plan length and cost, with
// the anchor figures beside them, then coverage per domain.  The anchors are constants below:
// FF 2.3 (enforced hill climbing + helpful actions) and Fast Downward (aibasel/downward 5ea8024:
// GBFS h_FF with preferred operators, A* LM-cut), 60 s limit, plans checked by VAL, measured on
// this kind of machine (2 cores, Debian 12).
//
//   planner_bench [--data DIR (datasets/ipc)] [--time-limit S (60)] [--config ff|gbfs|astar (all)]
//                 [--domain blocks|rovers|gripper|elevators (all)] [--process-runs N (15)]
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
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "planner/planner.hpp"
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

// Wall seconds of one `explica plan DOMAIN PROBLEM -o /dev/null` process; negative if it failed.
double process_wall_seconds(const std::string& domain, const std::string& problem) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> args = {EXPLICA_BINARY, "plan", domain, problem, "-o", "/dev/null"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, EXPLICA_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? wall : -1;
}

}  // namespace

int main(int argc, char** argv) {
  double time_limit = 60;
  std::string only_config, only_domain;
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
             "(5,913 expansions/s)\n\n");
  fmt::print("{:<6} {:<10} {:<22} {:>8} {:>9} {:>10} {:>11} {:>11} {:>6} {:>6} {:>8} {:>6}\n", "config", "domain", "task",
             "status", "wall s", "expansions", "evaluations", "eval/s", "length", "cost", "optimal", "valid");
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> coverage;
  for (std::string config : {"ff", "gbfs", "astar"}) {
    if (!only_config.empty() && config != only_config) continue;
    for (const auto& d : domains()) {
      if (!only_domain.empty() && d.name != only_domain) continue;
      for (const auto& p : d.problems) {
        const auto start = std::chrono::steady_clock::now();
        Task task = load_task_files(ipc + d.dir + "/domain.pddl", ipc + d.dir + "/" + p);
        PlannerConfig c;
        c.search = config;
        c.limits.time_seconds = time_limit;
        SearchResult r = solve_task(task, c);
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
  if (process_runs > 0) {
    fmt::print("\nWhole `explica plan` processes (default FF configuration), {} runs each: wall s median / min "
               "(goal < 0.05; FF 2.3 0.06-0.2, Fast Downward 0.35)\n",
               process_runs);
    for (const auto& d : domains()) {
      if (!only_domain.empty() && d.name != only_domain) continue;
      std::vector<double> walls;
      for (int run = 0; run < process_runs; ++run)
        walls.push_back(process_wall_seconds(ipc + d.dir + "/domain.pddl", ipc + d.dir + "/" + d.problems.front()));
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
