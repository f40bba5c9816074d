// explica plan | validate: the planner on PDDL files, with IPC plan files in and out.
#include <fmt/core.h>

#include <array>
#include <chrono>
#include <iostream>
#include <stdexcept>

#include "pipelines/command_registry.hpp"
#include "pipelines/output_paths.hpp"
#include "pipelines/stage_catalog.hpp"
#include "planner/plan_file.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"

namespace explica::cli {
namespace {

planner::Task load(const std::string& domain, const std::string& problem) {
  try {
    planner::Task task = planner::load_task_files(domain, problem);
    for (const auto& w : task.warnings()) fmt::print(stderr, "{}\n", w);
    return task;
  } catch (const planner::PddlError& e) {
    throw InputError(e.what());
  }
}

struct PlanArguments {
  std::string domain, problem, output, search = "ff", heuristic;
  double time_limit = 0;
  std::size_t memory_limit = 0;
  std::uint64_t max_expansions = 0, max_evaluations = 0;
  bool quiet = false;
};

int plan(const PlanArguments& a) {
  const auto start = std::chrono::steady_clock::now();
  planner::Task task = load(a.domain, a.problem);
  planner::PlannerConfig config;
  config.search = a.search;
  config.heuristic = a.heuristic;
  config.limits = {a.time_limit, a.memory_limit, a.max_expansions, a.max_evaluations};
  planner::SearchResult r;
  try {
    r = planner::solve_task(task, config);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.status == planner::SearchStatus::solved) {
    auto steps = planner::operator_names(task, r.plan);
    if (a.output.empty()) {
      if (!a.quiet) std::cout << planner::format_plan_text(steps, r.cost, task.unit_cost());
    } else {
      planner::write_plan_file(a.output, steps, r.cost, task.unit_cost());
    }
  }
  fmt::print(stderr,
             "planner {}: {}{}\ntime {:.3f} s (search {:.3f} s)\nexpansions {}\nevaluations {}\ngenerated {}\n"
             "evaluations/s {:.0f}\ninitial h {}\n",
             config.name(), planner::to_string(r.status), r.limit_reached.empty() ? "" : " (" + r.limit_reached + ")", wall,
             r.counters.wall_seconds, r.counters.expansions, r.counters.evaluations, r.counters.generated,
             r.counters.wall_seconds > 0 ? static_cast<double>(r.counters.evaluations) / r.counters.wall_seconds : 0.0,
             r.initial_h >= planner::kInfiniteCost ? std::string("infinite") : std::to_string(r.initial_h));
  if (!r.note.empty()) fmt::print(stderr, "note {}\n", r.note);
  if (r.status == planner::SearchStatus::solved) {
    fmt::print(stderr, "plan length {}\nplan cost {}\n", r.plan.size(), r.cost);
    return kExitOk;
  }
  return kExitNegative;
}

int validate(const std::string& domain, const std::string& problem, const std::string& plan_path) {
  planner::Task task = load(domain, problem);
  std::vector<std::string> steps;
  try {
    steps = planner::read_plan_file(plan_path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  planner::PlanValidation v = planner::validate_plan(task, steps);
  if (v.valid) {
    fmt::print("valid: {} steps, cost {}\n", steps.size(), v.cost);
    return kExitOk;
  }
  fmt::print("invalid: {}\n", v.reason);
  return kExitNegative;
}

// `explica plan`'s limits are the solve stage's: one table (stage_adapters/shared_parameters.cpp).
CLI::Validator solve_check(const std::string& parameter, const std::string& flag) {
  return pipelines::flag_check(pipelines::stage_parameter("solve", parameter), flag);
}

const CommandRegistration registration(20, [](CLI::App& app, int& exit_code) {
  auto args = std::make_shared<PlanArguments>();
  auto* plan_cmd = app.add_subcommand(
      "plan",
      "Solve a PDDL task; print the plan (IPC format) or write it with -o; statistics on stderr.\n"
      "Exit 0 solved, 1 unsolvable or a limit reached, 2 bad input.");
  plan_cmd->add_option("DOMAIN", args->domain, "PDDL domain file")->required();
  plan_cmd->add_option("PROBLEM", args->problem, "PDDL problem file")->required();
  plan_cmd->add_option("--search", args->search,
                       "ff: enforced hill climbing + helpful actions, best-first fallback (FF); "
                       "gbfs: greedy best-first with preferred operators; astar: A*, optimal with lmcut")
      ->check(CLI::IsMember({"ff", "gbfs", "astar"}))
      ->capture_default_str();
  plan_cmd->add_option("--heuristic", args->heuristic, "ff, add, max, lmcut or blind (default: ff; lmcut for astar)")
      ->check(CLI::IsMember({"ff", "add", "max", "lmcut", "blind"}));
  plan_cmd->add_option("-o,--output", args->output, "write the plan to this file (sas_plan format) instead of stdout")
      ->check(pipelines::output_folder_exists("-o"));
  plan_cmd->add_option("--time-limit", args->time_limit, "search time limit in seconds (0 = none)")
      ->check(solve_check("time_limit", "--time-limit"))
      ->capture_default_str();
  plan_cmd->add_option("--memory-limit", args->memory_limit, "limit of the search's tables in MB (0 = none)")
      ->check(solve_check("memory_mb", "--memory-limit"))
      ->capture_default_str();
  plan_cmd->add_option("--max-expansions", args->max_expansions, "deterministic expansion limit (0 = none)")
      ->check(solve_check("max_expansions", "--max-expansions"));
  plan_cmd->add_option("--max-evaluations", args->max_evaluations, "deterministic evaluation limit (0 = none)")
      ->check(solve_check("max_evaluations", "--max-evaluations"));
  plan_cmd->add_flag("-q,--quiet", args->quiet, "do not print the plan on stdout");
  on_run(plan_cmd, exit_code, [args] { return plan(*args); });

  auto paths = std::make_shared<std::array<std::string, 3>>();
  auto* validate_cmd = app.add_subcommand(
      "validate",
      "Check an IPC plan file against a PDDL task, like VAL.\n"
      "Exit 0 valid, 1 invalid (the first failing step and the precondition that does not hold, or the unmet goals), "
      "2 bad input.");
  validate_cmd->add_option("DOMAIN", (*paths)[0], "PDDL domain file")->required();
  validate_cmd->add_option("PROBLEM", (*paths)[1], "PDDL problem file")->required();
  validate_cmd->add_option("PLAN", (*paths)[2], "plan file: one (action args...) per line; ';' comments")->required();
  on_run(validate_cmd, exit_code, [paths] { return validate((*paths)[0], (*paths)[1], (*paths)[2]); });
});

}  // namespace
}  // namespace explica::cli
