#include <algorithm>
#include <stdexcept>

#include "planner/heuristics/lm_cut.hpp"
#include "planner/search/evaluator.hpp"
#include "planner/search/registry.hpp"

namespace explica::planner {

namespace {
const Goal* goal_or_null(const std::optional<Goal>& g) { return g ? &*g : nullptr; }
// The goal an evaluator aims at: set_goal's, else its own (nullptr: the task's).
const Goal* aimed(const Goal* set, const std::optional<Goal>& own) { return set ? set : goal_or_null(own); }
}  // namespace

FfEvaluator::FfEvaluator(const Task& task, std::optional<Goal> goal, Extraction extraction)
    : exploration_(task), goal_(std::move(goal)), extraction_(extraction) {}

void FfEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  const Goal* goal = aimed(aim_, goal_);
  out.value = extraction_ == Extraction::layered ? exploration_.h_ff_layered(c.state, goal, &plan_, true)
                                                 : exploration_.h_ff(c.state, goal, &plan_, true);
  out.preferred.assign(plan_.helpful.begin(), plan_.helpful.end());
}

bool FfEvaluator::set_goal(const Goal* goal) {
  aim_ = goal;
  return true;
}

AddEvaluator::AddEvaluator(const Task& task, std::optional<Goal> goal)
    : exploration_(task), goal_(std::move(goal)) {}
void AddEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) { out.value = exploration_.h_add(c.state, aimed(aim_, goal_)); }
bool AddEvaluator::set_goal(const Goal* goal) {
  aim_ = goal;
  return true;
}

MaxEvaluator::MaxEvaluator(const Task& task, std::optional<Goal> goal)
    : exploration_(task), goal_(std::move(goal)) {}
void MaxEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) { out.value = exploration_.h_max(c.state, aimed(aim_, goal_)); }
bool MaxEvaluator::set_goal(const Goal* goal) {
  aim_ = goal;
  return true;
}

LmCutEvaluator::LmCutEvaluator(const Task& task, std::optional<Goal> goal)
    : lmcut_(std::make_unique<LmCut>(task)), goal_(std::move(goal)) {}
LmCutEvaluator::~LmCutEvaluator() = default;
void LmCutEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) { out.value = lmcut_->value(c.state, aimed(aim_, goal_)); }
bool LmCutEvaluator::set_goal(const Goal* goal) {
  aim_ = goal;
  return true;
}

BlindEvaluator::BlindEvaluator(const Task& task) {
  min_cost_ = task.num_operators() ? kInfiniteCost : 0;
  for (const auto& op : task.operators()) min_cost_ = std::min(min_cost_, op.cost);
}
void BlindEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  out.value = c.task.is_goal(c.state) ? 0 : min_cost_;
}

std::unique_ptr<Evaluator> make_evaluator(const std::string& name, const Task& task, std::optional<Goal> goal) {
  const HeuristicEntry* h = find_heuristic(name);
  if (!h) throw std::invalid_argument("unknown heuristic '" + name + "' (expected " + spelled_list(heuristic_names()) + ")");
  return h->make(task, std::move(goal));
}

}  // namespace explica::planner
