// Plan length against FF 2.3 (issue 32 item 2): `explica plan` (--search ff) and FF 2.3 as
// whole processes on the same tasks, per domain: the tasks both solve, the geometric mean and the
// largest explica/FF plan-length ratio over them, each one's coverage, and CPU seconds per task
// (user + system of the process, over the tasks both solve; wall seconds beside).  Every plan of
// either planner is checked by explica's validator (FF's steps read as "(ACTION ARGS)").
// Goals printed beside the figures: geometric mean <= 1.0 over all tasks both solve, no domain
// above 1.10, coverage >= FF's, CPU per task <= FF's.
//
//   ff_length_bench --ff PATH [--data DIR (datasets/ipc)] [--extra DIR] [--domains a,b,...]
//                   [--tasks N (10)] [--time-limit S (60)] [--show-tasks]
//
// FF 2.3 is not in the repository: build it from FF-v2.3's sources (Hoffmann's release, e.g. the
// ff-family/FF-v2.3 folder of ssardina-planning/planners or FF-v2.3 of joseli82/RyPA; `make`, with
// -fcommon on GCC 10 and later) and pass the binary as --ff.  --data's committed sets are blocks
// 4-0 … 15-0, gripper and rovers (elevators-opt08 has action costs, which FF 2.3 cannot read).
// --extra is a folder of further IPC domains laid out alike (DOMAIN/domain.pddl, DOMAIN/*.pddl),
// e.g. a checkout of aibasel/downward-benchmarks (not committed): the first --tasks problems of
// each domain there, in name order.
#include <fcntl.h>
#include <fmt/core.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "planner/plan_file.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "tests/bench/bench_command_line.hpp"

namespace {

namespace fs = std::filesystem;
using namespace explica;

struct Run {
  bool finished = false;  // exited 0 before the limit
  double cpu = 0, wall = 0;
  std::optional<std::vector<std::string>> plan;  // steps, when a plan was printed and it validates
  bool invalid = false;                          // a plan was printed and it does not validate
};

// Runs argv with stdout into `out` and stderr discarded, killed after `limit` wall seconds.
Run run_process(const std::vector<std::string>& args, const fs::path& out, double limit) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  Run r;
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return r;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t w = wait4(pid, &status, WNOHANG, &usage);
    if (w == pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > limit) {
      kill(pid, SIGKILL);
      wait4(pid, &status, 0, &usage);
      r.wall = limit;
      r.cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
              static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
          static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
  r.finished = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return r;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// FF 2.3 prints "step    0: PICK-UP B" then "        1: STACK B A" ...; nullopt when it found no plan.
std::optional<std::vector<std::string>> ff_steps(const std::string& output) {
  if (output.find("found legal plan") == std::string::npos) return std::nullopt;
  static const std::regex step(R"(^(?:step)?\s+\d+: (.+)$)");
  std::vector<std::string> steps;
  std::istringstream in(output.substr(output.find("found legal plan")));
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, step)) steps.push_back("(" + m[1].str() + ")");
    else if (!steps.empty() && line.find("time spent") != std::string::npos) break;
  }
  return steps;
}

void check(const planner::Task& task, Run& r, std::optional<std::vector<std::string>> steps) {
  if (!r.finished || !steps) return;
  if (planner::validate_plan(task, *steps).valid) r.plan = std::move(steps);
  else r.invalid = true;
}

struct TaskFiles {
  std::string domain_name, domain, problem, label;
};

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The problems of `dir` (every .pddl but the domain), in name order with numbers compared as numbers.
std::vector<std::string> problems_of(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pddl" && e.path().filename().string().find("domain") == std::string::npos)
      out.push_back(e.path().filename().string());
  auto key = [](const std::string& s) {
    std::vector<std::pair<std::string, long>> parts;
    static const std::regex piece(R"((\D*)(\d*))");
    for (auto it = std::sregex_iterator(s.begin(), s.end(), piece); it != std::sregex_iterator(); ++it)
      if (it->length()) parts.push_back({(*it)[1].str(), (*it)[2].length() ? std::stol((*it)[2].str()) : -1});
    return parts;
  };
  std::sort(out.begin(), out.end(), [&](const std::string& a, const std::string& b) { return key(a) < key(b); });
  return out;
}

struct DomainFigures {
  int tasks = 0, both = 0, ours = 0, ff = 0, invalid = 0;
  double log_ratio_sum = 0, max_ratio = 0, cpu_ours = 0, cpu_ff = 0, wall_ours = 0, wall_ff = 0;
  std::string max_task;
  double geomean() const { return both ? std::exp(log_ratio_sum / both) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  std::string ff, data = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc", extra, domain_list;
  int tasks_per_domain = 10;
  double time_limit = 60;
  bool show_tasks = false;
  CLI::App app{"Plan length of `explica plan` (--search ff) against FF 2.3, as whole processes on the same tasks: per "
               "domain the tasks both solve, geometric mean and largest explica/FF plan-length ratio, coverage and "
               "CPU seconds per task of each; every plan validated. Goals: geometric mean <= 1.0, no domain above "
               "1.10, coverage >= FF's, CPU per task <= FF's.",
               "ff_length_bench"};
  app.add_option("--ff", ff, "the FF 2.3 binary (built from FF-v2.3's sources; not in the repository)")->required();
  explica::bench::add_data_option(app, data, "folder of the committed IPC tasks (blocks, gripper, rovers)");
  app.add_option("--extra", extra, "folder of further IPC domains (DOMAIN/domain.pddl, DOMAIN/*.pddl), e.g. a "
                                   "checkout of aibasel/downward-benchmarks");
  app.add_option("--domains", domain_list, "only these domains, comma-separated (default: all found)");
  app.add_option("--tasks", tasks_per_domain, "problems per --extra domain, the first in name order")
      ->check(explica::bench::at_least(1))
      ->capture_default_str();
  app.add_option("--time-limit", time_limit, "wall seconds per process")->capture_default_str();
  app.add_flag("--show-tasks", show_tasks, "one line per task too");
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  if (!fs::is_regular_file(ff)) {
    fmt::print(stderr, "ff_length_bench: --ff {}: no such file (build FF 2.3 from FF-v2.3's sources)\n", ff);
    return explica::bench::kExitBadUsage;
  }
  std::vector<TaskFiles> tasks;
  std::vector<std::string> order;
  const std::vector<std::string> only = split(domain_list);
  auto wanted = [&](const std::string& d) { return only.empty() || std::find(only.begin(), only.end(), d) != only.end(); };
  auto add = [&](const std::string& domain, const fs::path& dir, const std::string& problem) {
    if (std::find(order.begin(), order.end(), domain) == order.end()) order.push_back(domain);
    tasks.push_back({domain, (dir / "domain.pddl").string(), (dir / problem).string(), domain + "/" + problem});
  };
  std::vector<std::string> committed;
  for (int i = 4; i <= 15; ++i) committed.push_back("blocks/probBLOCKS-" + std::to_string(i) + "-0.pddl");
  for (int i = 1; i <= 10; ++i) committed.push_back(fmt::format("gripper/prob{:02d}.pddl", i));
  for (int i = 1; i <= 10; ++i) committed.push_back(fmt::format("rovers/p{:02d}.pddl", i));
  std::vector<std::string> needed = committed;
  for (const auto& d : {"blocks", "gripper", "rovers"}) needed.push_back(std::string(d) + "/domain.pddl");
  if (const auto code = explica::bench::missing_data("ff_length_bench", data, needed,
                                                     "copy it from aibasel/downward-benchmarks"))
    return *code;
  for (const auto& c : committed) {
    const std::string domain = c.substr(0, c.find('/'));
    if (wanted(domain)) add(domain, fs::path(data) / domain, c.substr(c.find('/') + 1));
  }
  if (!extra.empty()) {
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(extra))
      if (e.is_directory() && fs::is_regular_file(e.path() / "domain.pddl")) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const auto& dir : dirs) {
      std::string domain = dir.filename().string();
      if (std::find(order.begin(), order.end(), domain) != order.end()) domain += " (extra)";
      if (!wanted(dir.filename().string())) continue;
      const auto problems = problems_of(dir);
      for (std::size_t k = 0; k < problems.size() && k < static_cast<std::size_t>(tasks_per_domain); ++k)
        add(domain, dir, problems[k]);
    }
  }
  const fs::path scratch = fs::temp_directory_path() / ("ff_length_bench-" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  fmt::print("FF 2.3: {}\nexplica: {} plan DOMAIN PROBLEM -o PLAN --time-limit {}\n\n", ff, EXPLICA_BINARY, time_limit);
  std::map<std::string, DomainFigures> figures;
  for (const auto& t : tasks) {
    planner::Task task;
    try {
      task = planner::load_task_files(t.domain, t.problem);
    } catch (const std::exception& e) {
      fmt::print("  {:<44} explica cannot read it: {}\n", t.label, e.what());
      continue;
    }
    const fs::path plan_file = scratch / "explica.plan", out_file = scratch / "out.txt";
    fs::remove(plan_file);
    Run ours = run_process({EXPLICA_BINARY, "plan", t.domain, t.problem, "-o", plan_file.string(), "--time-limit",
                            fmt::format("{}", time_limit)},
                           out_file, time_limit + 5);
    std::optional<std::vector<std::string>> ours_steps;
    if (ours.finished && fs::exists(plan_file)) ours_steps = planner::read_plan_file(plan_file.string());
    check(task, ours, ours_steps);
    Run theirs = run_process({ff, "-o", t.domain, "-f", t.problem}, out_file, time_limit);
    check(task, theirs, ff_steps(read_all(out_file)));
    DomainFigures& f = figures[t.domain_name];
    ++f.tasks;
    f.ours += ours.plan ? 1 : 0;
    f.ff += theirs.plan ? 1 : 0;
    f.invalid += (ours.invalid ? 1 : 0) + (theirs.invalid ? 1 : 0);
    std::string ratio = "-";
    if (ours.plan && theirs.plan && !theirs.plan->empty()) {
      const double q = static_cast<double>(ours.plan->size()) / static_cast<double>(theirs.plan->size());
      ++f.both;
      f.log_ratio_sum += std::log(q);
      if (q > f.max_ratio) f.max_ratio = q, f.max_task = t.label;
      f.cpu_ours += ours.cpu, f.cpu_ff += theirs.cpu, f.wall_ours += ours.wall, f.wall_ff += theirs.wall;
      ratio = fmt::format("{:.3f}", q);
    }
    if (show_tasks)
      fmt::print("  {:<44} explica {:>4} ({:.2f} s)  FF {:>4} ({:.2f} s)  ratio {}{}{}\n", t.label,
                 ours.plan ? std::to_string(ours.plan->size()) : "-", ours.cpu,
                 theirs.plan ? std::to_string(theirs.plan->size()) : "-", theirs.cpu, ratio,
                 ours.invalid ? "  explica plan INVALID" : "", theirs.invalid ? "  FF plan INVALID" : "");
    std::fflush(stdout);
  }
  fs::remove_all(scratch);
  fmt::print("\n{:<28} {:>5} {:>5} {:>8} {:>8} {:<34} {:>9} {:>9} {:>11} {:>11}\n", "domain", "tasks", "both", "geomean",
             "max", "(task)", "cov ours", "cov FF", "cpu s ours", "cpu s FF");
  DomainFigures all;
  double worst_domain = 0;
  std::string worst_name;
  for (const auto& name : order) {
    const DomainFigures& f = figures[name];
    fmt::print("{:<28} {:>5} {:>5} {:>8.3f} {:>8.3f} {:<34} {:>9} {:>9} {:>11.3f} {:>11.3f}\n", name, f.tasks, f.both,
               f.geomean(), f.max_ratio, f.max_task, f.ours, f.ff, f.both ? f.cpu_ours / f.both : 0.0,
               f.both ? f.cpu_ff / f.both : 0.0);
    all.tasks += f.tasks, all.both += f.both, all.ours += f.ours, all.ff += f.ff, all.invalid += f.invalid;
    all.log_ratio_sum += f.log_ratio_sum, all.cpu_ours += f.cpu_ours, all.cpu_ff += f.cpu_ff;
    all.wall_ours += f.wall_ours, all.wall_ff += f.wall_ff;
    if (f.max_ratio > all.max_ratio) all.max_ratio = f.max_ratio, all.max_task = f.max_task;
    if (f.both && f.geomean() > worst_domain) worst_domain = f.geomean(), worst_name = name;
  }
  fmt::print("{:<28} {:>5} {:>5} {:>8.3f} {:>8.3f} {:<34} {:>9} {:>9} {:>11.3f} {:>11.3f}\n", "all", all.tasks, all.both,
             all.geomean(), all.max_ratio, all.max_task, all.ours, all.ff, all.both ? all.cpu_ours / all.both : 0.0,
             all.both ? all.cpu_ff / all.both : 0.0);
  fmt::print("\nwall s per task both solve: explica {:.3f}, FF 2.3 {:.3f}; invalid plans: {}\n",
             all.both ? all.wall_ours / all.both : 0.0, all.both ? all.wall_ff / all.both : 0.0, all.invalid);
  auto verdict = [](bool met) { return met ? "met" : "NOT met"; };
  fmt::print("goals: geometric mean {:.3f} <= 1.0 {}; worst domain {} {:.3f} <= 1.10 {}; coverage {} >= {} {}; "
             "cpu per task {:.3f} <= {:.3f} {}\n",
             all.geomean(), verdict(all.geomean() <= 1.0), worst_name, worst_domain, verdict(worst_domain <= 1.10),
             all.ours, all.ff, verdict(all.ours >= all.ff), all.both ? all.cpu_ours / all.both : 0.0,
             all.both ? all.cpu_ff / all.both : 0.0, verdict(all.cpu_ours <= all.cpu_ff));
  return 0;
}
