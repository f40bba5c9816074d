#include <algorithm>
#include <stdexcept>

#include "planner/heuristics/lm_cut.hpp"
#include "planner/search/evaluator.hpp"

namespace explica::planner {

namespace {
const Goal* goal_or_null(const std::optional<Goal>& g) { return g ? &*g : nullptr; }
}  // namespace

FfEvaluator::FfEvaluator(const Task& task, std::optional<Goal> goal, Extraction extraction)
    : exploration_(task), goal_(std::move(goal)), extraction_(extraction) {}

void FfEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  out.value = extraction_ == Extraction::layered ? exploration_.h_ff_layered(c.state, goal_or_null(goal_), &plan_, true)
                                                 : exploration_.h_ff(c.state, goal_or_null(goal_), &plan_, true);
  out.preferred.assign(plan_.helpful.begin(), plan_.helpful.end());
}

AddEvaluator::AddEvaluator(const Task& task, std::optional<Goal> goal) : exploration_(task), goal_(std::move(goal)) {}
void AddEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  out.value = exploration_.h_add(c.state, goal_or_null(goal_));
}

MaxEvaluator::MaxEvaluator(const Task& task, std::optional<Goal> goal) : exploration_(task), goal_(std::move(goal)) {}
void MaxEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  out.value = exploration_.h_max(c.state, goal_or_null(goal_));
}

LmCutEvaluator::LmCutEvaluator(const Task& task, std::optional<Goal> goal)
    : lmcut_(std::make_unique<LmCut>(task)), goal_(std::move(goal)) {}
LmCutEvaluator::~LmCutEvaluator() = default;
void LmCutEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  out.value = lmcut_->value(c.state, goal_or_null(goal_));
}

BlindEvaluator::BlindEvaluator(const Task& task) {
  min_cost_ = task.num_operators() ? kInfiniteCost : 0;
  for (const auto& op : task.operators()) min_cost_ = std::min(min_cost_, op.cost);
}
void BlindEvaluator::evaluate(const EvaluationContext& c, Evaluation& out) {
  out.value = c.task.is_goal(c.state) ? 0 : min_cost_;
}

std::unique_ptr<Evaluator> make_evaluator(const std::string& name, const Task& task, std::optional<Goal> goal) {
  if (name == "ff") return std::make_unique<FfEvaluator>(task, std::move(goal));
  if (name == "add") return std::make_unique<AddEvaluator>(task, std::move(goal));
  if (name == "max") return std::make_unique<MaxEvaluator>(task, std::move(goal));
  if (name == "lmcut") return std::make_unique<LmCutEvaluator>(task, std::move(goal));
  if (name == "blind") return std::make_unique<BlindEvaluator>(task);
  throw std::invalid_argument("unknown heuristic '" + name + "' (expected ff, add, max, lmcut or blind)");
}

}  // namespace explica::planner
