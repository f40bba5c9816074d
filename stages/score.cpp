#include "stages/score.hpp"

#include "stages/featurize.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/measures/panel_truth.hpp"
#include "stages/ordered_parallel_map.hpp"
#include "stages/task_cache.hpp"

namespace explica::stages {

crf::EncodedSequence encode_items(const crf::Model& model, const std::vector<formats::FeatureItem>& items) {
  crf::EncodedSequence encoded;
  std::vector<crf::NamedAttribute> named;
  for (const auto& item : items) {
    named.clear();
    for (const auto& a : item.attributes) named.push_back({a.name, a.value});
    model.encode_item(named, encoded);
  }
  return encoded;
}

std::vector<formats::StepLabel> predict_labels(const crf::Model& model, const std::vector<formats::FeatureItem>& items,
                                               LabelScheme scheme) {
  const std::vector<std::uint32_t> y = model.tag(encode_items(model, items));
  std::vector<formats::StepLabel> labels;
  labels.reserve(y.size());
  for (auto id : y) labels.push_back(decode_step_label(model.label_name(id), scheme));
  return labels;
}

void score(formats::RecordSource<formats::LabeledPlan>& plans, const crf::Model& model,
           formats::RecordSink<formats::Score>& out, const ScoreParameters& parameters) {
  const auto theta = measures::make_explicability_measure(parameters.explicability);
  const auto beta = measures::make_predictability_measure(parameters.predictability);
  const FeaturizeParameters featurize_parameters{parameters.templates, parameters.scheme};
  auto score_plan = [&](FeaturizeCache& cache, const formats::LabeledPlan& plan) {
    formats::LabeledPlan unlabeled;
    unlabeled.plan = plan.plan;
    const formats::FeatureSequence sequence = featurize_plan(unlabeled, cache, featurize_parameters);
    formats::Score s;
    s.plan_id = plan.plan.plan_id;
    s.group_id = plan.plan.problem.group_id.empty() ? plan.plan.problem.problem_id : plan.plan.problem.group_id;
    for (const auto& kv : plan.plan.problem.attributes)
      if (kv.key == "candidate_set") s.candidate_set = kv.value;
    s.model = parameters.model_id;
    s.predicted = predict_labels(model, sequence.items, parameters.scheme);
    s.theta = (*theta)(s.predicted);
    s.beta = (*beta)(s.predicted);
    if (!plan.labels.empty()) {
      s.theta_true = (*theta)(plan.labels);
      s.beta_true = (*beta)(plan.labels);
    }
    // Labeled by a simulated panel: the ground truth is the panel's mean (stages/label_panel.hpp).
    if (const auto panel = measures::panel_labels_of(plan.plan.problem); !panel.empty()) {
      s.theta_true = measures::panel_mean(*theta, panel);
      s.beta_true = measures::panel_mean(*beta, panel);
    }
    s.plan_length = plan.plan.actions.size();
    s.plan_cost = plan.plan.cost;
    return s;
  };
  ordered_parallel_map_with_state(plans, out, parameters.threads, [] { return PooledFeaturizeCache(); },
                                  [&](PooledFeaturizeCache& cache, const formats::LabeledPlan& plan) {
                                    return score_plan(cache.get(), plan);
                                  });
  out.close();
}

PlanScore score_plan(const planner::Task& task, const std::vector<std::string>& steps,
                     const std::vector<std::string>& public_goal, const crf::Model& model,
                     const FeatureTemplates& templates, LabelScheme scheme, const std::string& plan_id) {
  formats::LabeledPlan plan;
  plan.plan.plan_id = plan_id;
  plan.plan.actions = steps;
  plan.plan.problem.problem_id = task.problem_name();
  if (!public_goal.empty()) {
    plan.plan.problem.public_goal = public_goal;
  } else {
    for (const auto f : task.goal().facts) plan.plan.problem.public_goal.push_back(task.fact_name(f));
  }
  FeaturizeParameters parameters;
  parameters.templates = templates;
  parameters.scheme = scheme;
  const auto sequence = featurize_plan(plan, task, parameters);
  PlanScore out;
  out.labels = predict_labels(model, sequence.items, scheme);
  out.theta = measures::explicability(out.labels);
  out.beta = measures::predictability(out.labels);
  return out;
}

}  // namespace explica::stages
