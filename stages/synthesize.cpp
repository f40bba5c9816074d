#include "stages/synthesize.hpp"
#include "stages/ordered_parallel_map.hpp"

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "planner/planner.hpp"
#include "planner/validator.hpp"

namespace explica::stages {

std::string SynthesizeParameters::planner_name() const {
  char alpha[32];
  std::snprintf(alpha, sizeof alpha, "%g", objective.alpha);
  return std::string("ff-expd-") + to_string(objective.mode) + "-a" + alpha;
}

formats::Plan synthesize_plan(const formats::Problem& problem, const crf::Model& model,
                              const SynthesizeParameters& parameters) {
  formats::Plan plan;
  plan.planner = parameters.planner_name();
  plan.plan_id = problem.problem_id + "/" + plan.planner;
  plan.problem = problem;
  std::optional<planner::Task> task;
  try {
    task = planner::load_task(problem.domain_pddl, problem.problem_id + "/domain.pddl", problem.problem_pddl,
                              problem.problem_id + "/problem.pddl");
  } catch (const planner::PddlError& e) {
    throw std::runtime_error("problem " + problem.problem_id + ": " + e.what());
  }
  ExplicabilityModel m{&model, parameters.templates, parameters.scheme, parameters.explicability,
                       parameters.predictability};
  ExplicabilityEvaluator evaluator(*task, problem.public_goal, m, parameters.objective, parameters.incremental);
  planner::EhcOptions options;
  options.limits = parameters.limits;
  planner::SearchResult r = planner::enforced_hill_climbing(*task, evaluator, options);
  plan.status = planner::to_string(r.status);
  if (r.status == planner::SearchStatus::solved) {
    plan.actions = planner::operator_names(*task, r.plan);
    plan.cost = static_cast<double>(r.cost);
  }
  plan.statistics.expansions = r.counters.expansions;
  plan.statistics.evaluations = r.counters.evaluations;
  plan.statistics.generated = r.counters.generated;
  if (parameters.record_wall_time) plan.statistics.wall_seconds = r.counters.wall_seconds;
  return plan;
}

namespace {

void check(const SynthesizeParameters& p) {
  if (!(p.objective.alpha >= 0)) throw std::invalid_argument("alpha must be >= 0");
  measures::make_explicability_measure(p.explicability);
  measures::make_predictability_measure(p.predictability);
}

}  // namespace

void synthesize(formats::RecordSource<formats::Problem>& problems, const crf::Model& model,
                formats::RecordSink<formats::Plan>& plans, const SynthesizeParameters& parameters) {
  check(parameters);
  ordered_parallel_map(problems, plans, parameters.threads,
                       [&](const formats::Problem& problem) { return synthesize_plan(problem, model, parameters); });
  plans.close();
}

}  // namespace explica::stages
