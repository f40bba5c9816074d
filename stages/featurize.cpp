#include "stages/featurize.hpp"

#include "stages/ordered_parallel_map.hpp"
#include "stages/task_cache.hpp"

namespace explica::stages {

formats::FeatureSequence featurize_plan(const formats::LabeledPlan& plan, const planner::Task& task,
                                        const FeaturizeParameters& parameters) {
  const auto& actions = plan.plan.actions;
  if (!plan.labels.empty() && plan.labels.size() != actions.size() + 1)
    throw std::runtime_error("plan " + plan.plan.plan_id + ": " + std::to_string(plan.labels.size()) +
                             " labels for " + std::to_string(actions.size()) + " actions (want actions + 1, a_0 first)");
  PlanFeaturizer featurizer(task, plan.plan.problem.public_goal, parameters.templates);
  formats::FeatureSequence sequence;
  sequence.sequence_id = plan.plan.plan_id;
  sequence.group_id = plan.plan.problem.group_id.empty() ? plan.plan.problem.problem_id : plan.plan.problem.group_id;
  sequence.templates = parameters.templates.spec();
  try {
    sequence.items = featurizer.featurize(actions);
  } catch (const PlanStepError& e) {
    throw std::runtime_error("plan " + plan.plan.plan_id + ", " + e.what());
  }
  for (std::size_t i = 0; i < plan.labels.size(); ++i)
    sequence.items[i].label = encode_step_label(plan.labels[i], parameters.scheme);
  return sequence;
}

void featurize(formats::RecordSource<formats::LabeledPlan>& plans, formats::RecordSink<formats::FeatureSequence>& out,
               const FeaturizeParameters& parameters) {
  ordered_parallel_map_with_state(
      plans, out, parameters.threads, [] { return TaskCache(); },
      [&](TaskCache& tasks, const formats::LabeledPlan& plan) {
        return featurize_plan(plan, *tasks.get(plan.plan.problem), parameters);
      });
  out.close();
}

}  // namespace explica::stages
