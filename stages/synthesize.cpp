#include "stages/synthesize.hpp"

#include <cstdio>
#include <stdexcept>

#include "planner/planner.hpp"
#include "stages/ordered_parallel_map.hpp"
#include "stages/solve.hpp"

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
  const planner::Task task = load_problem_task(problem);
  record_search_result(task, synthesize_task(task, problem.public_goal, model, parameters), parameters.limits,
                       parameters.record_wall_time, plan);
  return plan;
}

namespace {

void check(const SynthesizeParameters& p) {
  if (!(p.objective.alpha >= 0)) throw std::invalid_argument("alpha must be >= 0");
  measures::make_explicability_measure(p.explicability);
  measures::make_predictability_measure(p.predictability);
}

}  // namespace

planner::SearchResult synthesize_task(const planner::Task& task, const std::vector<std::string>& public_goal,
                                      const crf::Model& model, const SynthesizeParameters& parameters) {
  check(parameters);
  ExplicabilityModel m{&model, parameters.templates, parameters.scheme, parameters.explicability,
                       parameters.predictability};
  ExplicabilityEvaluator evaluator(task, public_goal, m, parameters.objective, parameters.incremental);
  planner::EhcOptions options;
  options.limits = parameters.limits;
  options.techniques = parameters.techniques;
  return planner::enforced_hill_climbing(task, evaluator, options);
}

void synthesize(formats::RecordSource<formats::Problem>& problems, const crf::Model& model,
                formats::RecordSink<formats::Plan>& plans, const SynthesizeParameters& parameters) {
  check(parameters);
  ordered_parallel_map(problems, plans, parameters.threads,
                       [&](const formats::Problem& problem) { return synthesize_plan(problem, model, parameters); });
  plans.close();
}

}  // namespace explica::stages
