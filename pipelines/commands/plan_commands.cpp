// explica plan | validate | explain: the planner on PDDL files, with IPC plan files in and out.
// `plan --search ff-expd --model MODEL` is FF-EXPD (the synthesize stage's search,
// stages::synthesize_task) on one task; `explain` prints stages/explanation.hpp's explanation.
//
// Exit codes: a file that cannot be read ("FILE: is a folder", "FILE: cannot read: REASON") or
// a PDDL or plan file error is bad input, exit 2.  Grounding that passes its memory bound
// (--memory-limit, or default_grounding_memory_mb() when it is 0) is a reached limit, exit 1,
// like the search's limits: the input is valid, the task too large for the bound.
#include <fmt/core.h>

#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>

#include "formats/text_file.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "planner/plan_file.hpp"
#include "planner/planner.hpp"
#include "planner/search/registry.hpp"
#include "planner/validator.hpp"
#include "pipelines/stage_adapters/model_input.hpp"
#include "pipelines/stage_adapters/search_parameters.hpp"
#include "stages/domain_identity.hpp"
#include "stages/explanation.hpp"
#include "stages/search_catalog.hpp"
#include "stages/synthesize.hpp"

namespace explica::cli {
namespace {

// Grounding stopped at its memory bound; the command exits 1 after printing it.
struct GroundingLimitReached {
  std::string message;
};

planner::Task load(const std::string& domain, const std::string& problem, std::size_t memory_limit_mb) {
  try {
    planner::Task task = planner::load_task_files(domain, problem, planner::GroundingLimits{memory_limit_mb});
    for (const auto& w : task.warnings()) fmt::print(stderr, "{}\n", w);
    return task;
  } catch (const planner::PddlError& e) {
    throw InputError(e.what());
  } catch (const formats::TextFileError& e) {
    throw InputError(e.what());
  } catch (const planner::GroundingLimitError& e) {
    throw GroundingLimitReached{e.what()};
  }
}

int limit_reached(const GroundingLimitReached& e) {
  fmt::print(stderr, "explica: {}\n", e.message);
  return kExitNegative;
}

// The searches that need --model ("ff-expd").
std::string model_searches() {
  std::vector<std::string> names;
  for (const auto& c : stages::search_choices())
    if (c.needs_model) names.push_back(c.name);
  return planner::spelled_list(names);
}

// "ff for ff, ff for gbfs, lmcut for astar".
std::string default_heuristics() {
  std::string out;
  for (const auto& s : planner::search_registry())
    out += (out.empty() ? "" : ", ") + std::string(s.default_heuristic) + " for " + std::string(s.name);
  return out;
}

struct PlanArguments {
  std::string domain, problem, output, search = "ff", heuristic;
  std::string model, mode = "theta";   // ff-expd
  std::vector<std::string> public_goal;
  double alpha = 1.0;
  double time_limit = 0;
  std::size_t memory_limit = 0;
  std::uint64_t max_expansions = 0, max_evaluations = 0;
  bool quiet = false;
  bool allow_other_domain = false;
  bool no_goal_agenda = false, no_added_goal_deletion = false;
};

// The domain of the task, for the model check (pipelines::check_model_domain): its name and
// signature from the parsed domain, its text's hash from the file.
void check_model_domain(const pipelines::ModelInput& model, const planner::Task& task, const std::string& domain_file,
                        bool allow_other_domain) {
  std::string text;
  try {
    text = formats::read_text_file(domain_file, "PDDL file");
  } catch (const formats::TextFileError& e) {
    throw InputError(e.what());
  }
  pipelines::check_model_domain(model, stages::domain_identity(task.domain(), text), allow_other_domain,
                                "--allow-other-domain");
}

// G for the task (--public-goal, else the problem's goal), a bad atom an input error.
std::vector<std::string> public_goal_of(const planner::Task& task, const std::vector<std::string>& atoms) {
  try {
    return stages::public_goal_atoms(task, atoms);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--public-goal: ") + e.what());
  }
}

// A plan's θ and β as the model predicts them, for the comparison line on stderr.
std::string measured(const planner::Task& task, const planner::SearchResult& r, const std::vector<std::string>& goal,
                     const stages::ExplanationModel& model) {
  if (r.status != planner::SearchStatus::solved)
    return std::string(planner::to_string(r.status)) + (r.limit_reached.empty() ? "" : " (" + r.limit_reached + ")");
  const stages::PlanPrediction p = stages::predict_plan(task, planner::operator_names(task, r.plan), goal, model);
  return fmt::format("length {}, cost {}, theta {:.4f}, beta {:.4f}", r.plan.size(), r.cost, p.theta, p.beta);
}

int plan(const PlanArguments& a) {
  const auto start = std::chrono::steady_clock::now();
  const stages::SearchChoice* choice = stages::find_search_choice(a.search);
  const bool explicable = choice && choice->needs_model;
  if (!explicable && (!a.model.empty() || !a.public_goal.empty()))
    throw InputError("--model and --public-goal are for --search " + model_searches() + " (explicable planning)");
  if (explicable && a.model.empty())
    throw InputError("--search " + a.search +
                     " needs --model MODEL (a model file the train stage wrote, e.g. out/quickstart/model.rec)");
  if (explicable && !a.heuristic.empty())
    throw InputError("--heuristic: " + a.search +
                     "'s heuristic is h_FF plus the CRF term (stages/explicability_evaluator.hpp); drop --heuristic");
  planner::Task task;
  try {
    task = load(a.domain, a.problem, a.memory_limit);
  } catch (const GroundingLimitReached& e) {
    return limit_reached(e);
  }
  planner::PlannerConfig config;
  config.search = explicable ? "ff" : a.search;
  config.heuristic = a.heuristic;
  config.limits = {a.time_limit, a.memory_limit, a.max_expansions, a.max_evaluations};
  config.techniques = {!a.no_goal_agenda, !a.no_added_goal_deletion};
  std::string name;
  planner::SearchResult r, plain;
  std::optional<pipelines::ModelInput> model;
  std::vector<std::string> goal;
  stages::SynthesizeParameters synthesis;
  if (explicable) {
    model = pipelines::load_model_file(a.model);
    check_model_domain(*model, task, a.domain, a.allow_other_domain);
    goal = public_goal_of(task, a.public_goal);
    synthesis.objective.mode = stages::parse_explicability_mode(a.mode);
    synthesis.objective.alpha = a.alpha;
    synthesis.templates = model->templates;
    synthesis.scheme = model->scheme;
    synthesis.limits = config.limits;
    synthesis.techniques = config.techniques;
    name = synthesis.planner_name();
  } else {
    name = config.name();
  }
  try {
    r = explicable ? stages::synthesize_task(task, goal, model->model, synthesis) : planner::solve_task(task, config);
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
             name, planner::to_string(r.status), r.limit_reached.empty() ? "" : " (" + r.limit_reached + ")", wall,
             r.counters.wall_seconds, r.counters.expansions, r.counters.evaluations, r.counters.generated,
             r.counters.wall_seconds > 0 ? static_cast<double>(r.counters.evaluations) / r.counters.wall_seconds : 0.0,
             r.initial_h >= planner::kInfiniteCost ? std::string("infinite") : std::to_string(r.initial_h));
  if (!r.note.empty()) fmt::print(stderr, "note {}\n", r.note);
  if (r.status == planner::SearchStatus::solved) fmt::print(stderr, "plan length {}\nplan cost {}\n", r.plan.size(), r.cost);
  if (explicable) {
    // Plain FF under the same limits, both plans measured by the same model for the same G.
    config.search = "ff";
    plain = planner::solve_task(task, config);
    const stages::ExplanationModel m{&model->model, model->templates, model->scheme, synthesis.explicability,
                                     synthesis.predictability};
    std::string shown;
    for (const auto& g : goal) shown += (shown.empty() ? "" : " ") + g;
    fmt::print(stderr, "public goal G: {}\n{} plan: {}\nff plan: {}\n", shown, name, measured(task, r, goal, m),
               measured(task, plain, goal, m));
  }
  return r.status == planner::SearchStatus::solved ? kExitOk : kExitNegative;
}

int validate(const std::string& domain, const std::string& problem, const std::string& plan_path,
             std::size_t memory_limit_mb) {
  planner::Task task;
  try {
    task = load(domain, problem, memory_limit_mb);
  } catch (const GroundingLimitReached& e) {
    return limit_reached(e);
  }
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

struct ExplainArguments {
  std::string domain, problem, plan, model;
  std::vector<std::string> public_goal;
  std::size_t memory_limit = 0;
  bool json = false;
  bool allow_other_domain = false;
};

// Validates first (an invalid plan is a negative answer, exit 1, as `explica validate` says it:
// the step and the precondition), then the explanation of stages/explanation.hpp on stdout.
int explain(const ExplainArguments& a) {
  planner::Task task;
  try {
    task = load(a.domain, a.problem, a.memory_limit);
  } catch (const GroundingLimitReached& e) {
    return limit_reached(e);
  }
  std::vector<std::string> steps;
  try {
    steps = planner::read_plan_file(a.plan);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  const std::vector<std::string> goal = public_goal_of(task, a.public_goal);
  std::optional<pipelines::ModelInput> model;
  if (!a.model.empty()) {
    model = pipelines::load_model_file(a.model);
    check_model_domain(*model, task, a.domain, a.allow_other_domain);
  }
  const planner::PlanValidation v = planner::validate_plan(task, steps);
  if (!v.valid) {
    fmt::print(stderr, "explica: {}: invalid: {}\n", a.plan, v.reason);
    return kExitNegative;
  }
  std::optional<stages::ExplanationModel> m;
  if (model) m = stages::ExplanationModel{&model->model, model->templates, model->scheme};
  const stages::PlanExplanation e = stages::explain_plan(task, v.operators, goal, m ? &*m : nullptr);
  if (a.json)
    fmt::print("{}\n", stages::explanation_json(e).dump(2));
  else
    fmt::print("{}", stages::explanation_text(e));
  return kExitOk;
}

// --search's help: every search of stages/search_catalog.hpp with its summary.
std::string search_help() {
  std::string out;
  for (const auto& c : stages::search_choices())
    out += (out.empty() ? "" : "; ") + c.name + ": " + c.summary + (c.needs_model ? " (needs --model; θ and β of its plan and of plain FF's on stderr)" : "");
  return out;
}

// `explica plan`'s limits are the solve stage's, and --mode and --alpha synthesize's: one table
// each (stage_adapters/search_parameters.cpp).
CLI::Validator solve_check(const std::string& parameter, const std::string& flag) {
  static const std::vector<pipelines::ParameterSpec> specs = pipelines::search_parameters();
  return pipelines::flag_check(pipelines::parameter_named(specs, parameter), flag);
}
CLI::Validator objective_check(const std::string& parameter, const std::string& flag) {
  static const std::vector<pipelines::ParameterSpec> specs = pipelines::explicable_objective_parameters();
  return pipelines::flag_check(pipelines::parameter_named(specs, parameter), flag);
}

const CommandRegistration registration(20, [](CLI::App& app, int& exit_code) {
  auto args = std::make_shared<PlanArguments>();
  auto* plan_cmd = app.add_subcommand(
      "plan",
      "Solve a PDDL task; print the plan (IPC format) or write it with -o; statistics on stderr.\n"
      "Exit 0 solved, 1 unsolvable or a limit reached, 2 bad input.");
  plan_cmd->add_option("DOMAIN", args->domain, "PDDL domain file")->required();
  plan_cmd->add_option("PROBLEM", args->problem, "PDDL problem file")->required();
  plan_cmd->add_option("--search", args->search, search_help())
      ->check(CLI::IsMember(stages::search_choice_names()))
      ->capture_default_str();
  plan_cmd->add_flag("--no-goal-agenda", args->no_goal_agenda,
                     "ff, ff-expd: plan for the whole goal at once, not FF 2.3's goal agenda entry by entry "
                     "(stage parameter goal_agenda)");
  plan_cmd->add_flag("--no-added-goal-deletion", args->no_added_goal_deletion,
                     "ff, ff-expd: keep states whose relaxed plan deletes the goal just added (stage parameter "
                     "added_goal_deletion)");
  plan_cmd->add_option("--model", args->model,
                       "ff-expd: CRF model file (a pipeline's model.rec, or explica train); its feature templates and "
                       "label scheme come with it");
  plan_cmd->add_option("--public-goal", args->public_goal,
                       "ff-expd: the goal G the watcher knows, atoms of the problem's goal \"(at ball1 roomb)\" "
                       "(repeatable; default: the whole goal)");
  plan_cmd->add_option("--mode", args->mode, "ff-expd: what the CRF term penalises (theta, beta or both)")
      ->check(objective_check("mode", "--mode"))
      ->capture_default_str();
  plan_cmd->add_option("--alpha", args->alpha, "ff-expd: weight of the CRF term in plan steps (0 = plain FF)")
      ->check(objective_check("alpha", "--alpha"))
      ->capture_default_str();
  plan_cmd->add_option("--heuristic", args->heuristic,
                       planner::spelled_list(planner::heuristic_names()) + " (default: the search's: " + default_heuristics() + ")")
      ->check(CLI::IsMember(planner::heuristic_names()));
  plan_cmd->add_option("-o,--output", args->output, "write the plan to this file (sas_plan format) instead of stdout")
      ->check(pipelines::output_folder_exists("-o"));
  plan_cmd->add_option("--time-limit", args->time_limit, "search time limit in seconds (0 = none)")
      ->check(solve_check("time_limit", "--time-limit"))
      ->capture_default_str();
  plan_cmd->add_option("--memory-limit", args->memory_limit, "limit in MB of grounding's tables and, apart, of the search's tables (0 = no limit for the "
                       "search; for grounding a quarter of physical memory, at most 4096 MB)")
      ->check(solve_check("memory_mb", "--memory-limit"))
      ->capture_default_str();
  plan_cmd->add_option("--max-expansions", args->max_expansions, "deterministic expansion limit (0 = none)")
      ->check(solve_check("max_expansions", "--max-expansions"));
  plan_cmd->add_option("--max-evaluations", args->max_evaluations, "deterministic evaluation limit (0 = none)")
      ->check(solve_check("max_evaluations", "--max-evaluations"));
  plan_cmd->add_flag("-q,--quiet", args->quiet, "do not print the plan on stdout");
  plan_cmd->add_flag("--allow-other-domain", args->allow_other_domain,
                     "ff-expd: use a model trained on another domain (refused otherwise, exit 2; for domains that "
                     "share predicates)");
  on_run(plan_cmd, exit_code, [args] { return plan(*args); });

  auto paths = std::make_shared<std::array<std::string, 3>>();
  auto validate_memory_limit = std::make_shared<std::size_t>(0);
  auto* validate_cmd = app.add_subcommand(
      "validate",
      "Check an IPC plan file against a PDDL task, like VAL.\n"
      "Exit 0 valid, 1 invalid (the first failing step and the precondition that does not hold, or the unmet goals), "
      "2 bad input.");
  validate_cmd->add_option("DOMAIN", (*paths)[0], "PDDL domain file")->required();
  validate_cmd->add_option("PROBLEM", (*paths)[1], "PDDL problem file")->required();
  validate_cmd->add_option("PLAN", (*paths)[2], "plan file: one (action args...) per line; ';' comments")->required();
  validate_cmd
      ->add_option("--memory-limit", *validate_memory_limit,
                   "limit of grounding's tables in MB (0 = a quarter of physical memory, at most 4096 MB)")
      ->check(solve_check("memory_mb", "--memory-limit"))
      ->capture_default_str();
  on_run(validate_cmd, exit_code, [paths, validate_memory_limit] {
    return validate((*paths)[0], (*paths)[1], (*paths)[2], *validate_memory_limit);
  });

  auto e = std::make_shared<ExplainArguments>();
  auto* explain_cmd = app.add_subcommand(
      "explain",
      "Explain a plan action by action: the causal links (which earlier actions each needs, with the facts; which "
      "later actions and goal atoms it supports), and with --model the model's current and next labels with their "
      "marginal probabilities, the actions a watcher most likely cannot explain (∅) and why, and θ and β.\n"
      "Exit 0 explained, 1 the plan is invalid (the step and the precondition, as validate says), 2 bad input.");
  explain_cmd->add_option("DOMAIN", e->domain, "PDDL domain file")->required();
  explain_cmd->add_option("PROBLEM", e->problem, "PDDL problem file")->required();
  explain_cmd->add_option("PLAN", e->plan, "plan file: one (action args...) per line; ';' comments")->required();
  explain_cmd->add_option("--model", e->model, "CRF model file (a pipeline's model.rec); without it, the causal part only");
  explain_cmd->add_option("--public-goal", e->public_goal,
                          "the goal G the watcher knows, atoms of the problem's goal \"(at ball1 roomb)\" "
                          "(repeatable; default: the whole goal)");
  explain_cmd->add_flag("--json", e->json,
                        "JSON for a program: one entry per action in \"actions\" (fields: stages/explanation.hpp, "
                        "docs/own-domain.md)");
  explain_cmd
      ->add_option("--memory-limit", e->memory_limit,
                   "limit of grounding's tables in MB (0 = a quarter of physical memory, at most 4096 MB)")
      ->check(solve_check("memory_mb", "--memory-limit"))
      ->capture_default_str();
  explain_cmd->add_flag("--allow-other-domain", e->allow_other_domain,
                        "use a model trained on another domain (refused otherwise, exit 2; for domains that share "
                        "predicates)");
  on_run(explain_cmd, exit_code, [e] { return explain(*e); });
});

}  // namespace
}  // namespace explica::cli
