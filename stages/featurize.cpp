#include "stages/featurize.hpp"

#include <algorithm>
#include <mutex>
#include <vector>

#include "stages/domain_identity.hpp"
#include "stages/ordered_parallel_map.hpp"
#include "stages/task_cache.hpp"
#include "stages/task_set.hpp"

namespace explica::stages {

namespace {

formats::FeatureSequence featurize_with(const formats::LabeledPlan& plan, PlanFeaturizer& featurizer,
                                        const FeaturizeParameters& parameters) {
  const auto& actions = plan.plan.actions;
  if (!plan.labels.empty() && plan.labels.size() != actions.size() + 1)
    throw std::runtime_error("plan " + plan.plan.plan_id + ": " + std::to_string(plan.labels.size()) +
                             " labels for " + std::to_string(actions.size()) + " actions (want actions + 1, a_0 first)");
  formats::FeatureSequence sequence;
  sequence.sequence_id = plan.plan.plan_id;
  sequence.group_id = plan.plan.problem.group_id.empty() ? plan.plan.problem.problem_id : plan.plan.problem.group_id;
  sequence.templates = parameters.templates.spec();
  // Plans featurized for scoring (explain, score) may come without their domain's text.
  if (!plan.plan.problem.domain_pddl.empty())
    sequence.attributes = domain_provenance(
        domain_identity(plan.plan.problem.domain_pddl, plan.plan.problem.problem_id + "/domain.pddl"), plan.plan.problem);
  try {
    sequence.items = featurizer.featurize(actions);
  } catch (const PlanStepError& e) {
    throw std::runtime_error("plan " + plan.plan.plan_id + ", " + e.what());
  }
  // A declared task set (stages/task_set.hpp) is the vocabulary: a label outside it is an error
  // here, before the CRF learns a task the domain does not have.
  if (!plan.labels.empty() && std::any_of(plan.plan.problem.attributes.begin(), plan.plan.problem.attributes.end(),
                                          [](const formats::KeyValue& kv) { return kv.key == kTasksAttribute; })) {
    const TaskSet tasks = task_set_of(plan.plan.problem);
    for (std::size_t i = 0; i < plan.labels.size(); ++i)
      for (const auto* set : {&plan.labels[i].current, &plan.labels[i].next})
        for (const auto& task : *set)
          if (!tasks.contains(task) && !(i == 0 && set == &plan.labels[i].current && task == "START"))
            throw std::runtime_error("plan " + plan.plan.plan_id + ", step " + std::to_string(i) + ": label task '" +
                                     task + "' is not in the problem's declared task set");
  }
  for (std::size_t i = 0; i < plan.labels.size(); ++i)
    sequence.items[i].label = encode_step_label(plan.labels[i], parameters.scheme);
  return sequence;
}

}  // namespace

formats::FeatureSequence featurize_plan(const formats::LabeledPlan& plan, const planner::Task& task,
                                        const FeaturizeParameters& parameters) {
  PlanFeaturizer featurizer(task, plan.plan.problem.public_goal, parameters.templates);
  return featurize_with(plan, featurizer, parameters);
}

PlanFeaturizer::SharedTables TaskTables::get(const CachedTask& task, const std::vector<std::string>& public_goal,
                                              const FeatureTemplates& templates) {
  const planner::Goal goal = task.task->make_goal(public_goal);
  auto it = entries_.begin();
  while (it != entries_.end() && (it->shape != task.shape || it->facts != goal.facts || it->negated != goal.negated ||
                                  it->impossible != goal.impossible))
    ++it;
  if (it == entries_.end()) {
    entries_.push_front({task.shape, goal.facts, goal.negated, goal.impossible, {}});
    constexpr std::size_t kKept = 2;
    if (entries_.size() > kKept) entries_.pop_back();
  } else {
    entries_.splice(entries_.begin(), entries_, it);
  }
  PlanFeaturizer::SharedTables& tables = entries_.front().tables;
  if (templates.uses_exploration() && !tables.exploration)
    tables.exploration = std::make_shared<planner::RelaxedExploration>(*task.shape);
  if (templates.uses_exact_distances() && !tables.exact)
    tables.exact = std::make_shared<planner::ExactGoalDistance>(*task.shape, goal);
  return tables;
}

formats::FeatureSequence featurize_plan(const formats::LabeledPlan& plan, FeaturizeCache& cache,
                                        const FeaturizeParameters& parameters) {
  const CachedTask task = cache.tasks.lookup(plan.plan.problem);
  const auto& goal = plan.plan.problem.public_goal;
  PlanFeaturizer featurizer(*task.task, goal, parameters.templates, cache.tables.get(task, goal, parameters.templates));
  return featurize_with(plan, featurizer, parameters);
}

namespace {

std::mutex pool_mutex;
std::vector<std::unique_ptr<FeaturizeCache>> pool;  // caches no stage run holds now

}  // namespace

PooledFeaturizeCache::PooledFeaturizeCache() {
  {
    const std::lock_guard lock(pool_mutex);
    if (!pool.empty()) {
      cache_ = std::move(pool.back());
      pool.pop_back();
    }
  }
  if (!cache_) cache_ = std::make_unique<FeaturizeCache>();
}

PooledFeaturizeCache::~PooledFeaturizeCache() {
  if (!cache_) return;  // moved from
  const std::lock_guard lock(pool_mutex);
  pool.push_back(std::move(cache_));
}

void featurize(formats::RecordSource<formats::LabeledPlan>& plans, formats::RecordSink<formats::FeatureSequence>& out,
               const FeaturizeParameters& parameters) {
  ordered_parallel_map_with_state(
      plans, out, parameters.threads, [] { return PooledFeaturizeCache(); },
      [&](PooledFeaturizeCache& cache, const formats::LabeledPlan& plan) {
        return featurize_plan(plan, cache.get(), parameters);
      });
  out.close();
}

}  // namespace explica::stages
