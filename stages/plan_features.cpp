#include "stages/plan_features.hpp"

#include <algorithm>
#include <stdexcept>

namespace explica::stages {
namespace {

std::vector<std::string_view> split_atom(std::string_view atom) {
  // "(p a b)" -> {"p", "a", "b"}
  std::vector<std::string_view> parts;
  if (atom.size() >= 2 && atom.front() == '(' && atom.back() == ')') atom = atom.substr(1, atom.size() - 2);
  std::size_t i = 0;
  while (i < atom.size()) {
    while (i < atom.size() && atom[i] == ' ') ++i;
    const std::size_t start = i;
    while (i < atom.size() && atom[i] != ' ') ++i;
    if (i > start) parts.push_back(atom.substr(start, i - start));
  }
  return parts;
}

}  // namespace

std::string_view action_name_of(std::string_view ground_action) {
  const auto parts = split_atom(ground_action);
  return parts.empty() ? std::string_view{} : parts.front();
}

FeatureTemplates FeatureTemplates::parse(std::string_view spec) {
  FeatureTemplates t{false, false, false, false, false, false, false};
  if (spec == "paper") return FeatureTemplates{};
  if (spec == "ours") return FeatureTemplates{true, true, true, true, true, true, true};
  std::size_t start = 0;
  while (start < spec.size()) {
    auto comma = spec.find(',', start);
    if (comma == std::string_view::npos) comma = spec.size();
    const auto name = spec.substr(start, comma - start);
    if (name == "action") t.action = true;
    else if (name == "action_args") t.action_args = true;
    else if (name == "state") t.state = true;
    else if (name == "added") t.added = true;
    else if (name == "deleted") t.deleted = true;
    else if (name == "lifted") t.lifted = true;
    else if (name == "goal_progress") t.goal_progress = true;
    else
      throw std::invalid_argument("unknown feature template '" + std::string(name) +
                                  "' (paper, ours, or a list of: action, action_args, state, added, deleted, lifted, "
                                  "goal_progress)");
    start = comma + 1;
  }
  return t;
}

std::string FeatureTemplates::spec() const {
  std::string s;
  auto put = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ',';
    s += name;
  };
  put(action, "action");
  put(action_args, "action_args");
  put(state, "state");
  put(added, "added");
  put(deleted, "deleted");
  put(lifted, "lifted");
  put(goal_progress, "goal_progress");
  return s;
}

PlanFeaturizer::PlanFeaturizer(const planner::Task& task, const std::vector<std::string>& public_goal,
                               FeatureTemplates templates)
    : task_(task), templates_(templates), public_goal_(task.make_goal(public_goal)) {
  for (const auto& atom : public_goal) {
    const auto parts = split_atom(planner::Task::normalize_name(atom));
    for (std::size_t k = 1; k < parts.size(); ++k) goal_objects_.emplace(parts[k]);
  }
  if (templates_.goal_progress) exploration_ = std::make_unique<planner::RelaxedExploration>(task_);
}

void PlanFeaturizer::add(formats::FeatureItem& item, std::string name) const {
  item.attributes.push_back(formats::Attribute{std::move(name), 1.0});
}

std::string PlanFeaturizer::lifted(std::string_view ground_atom) const {
  const auto parts = split_atom(ground_atom);
  std::string out = "(";
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (k) out += ' ';
    if (k == 0) out += parts[k];
    else out += goal_objects_.count(std::string(parts[k])) ? "G" : "*";
  }
  return out + ")";
}

std::int64_t PlanFeaturizer::public_goal_distance(const planner::State& s) {
  if (!exploration_) exploration_ = std::make_unique<planner::RelaxedExploration>(task_);
  return exploration_->h_ff(s, &public_goal_, nullptr, false);
}

void PlanFeaturizer::add_state_features(const planner::State& s, formats::FeatureItem& item) {
  if (!templates_.state && !templates_.lifted) return;
  const auto atoms = task_.atoms(s);
  if (templates_.state)
    for (const auto& atom : atoms) add(item, "s=" + atom);
  if (templates_.lifted) {
    std::vector<std::string> lifted_atoms;
    for (const auto& atom : atoms) lifted_atoms.push_back("ls=" + lifted(atom));
    std::sort(lifted_atoms.begin(), lifted_atoms.end());
    lifted_atoms.erase(std::unique(lifted_atoms.begin(), lifted_atoms.end()), lifted_atoms.end());
    for (auto& a : lifted_atoms) add(item, std::move(a));
    std::size_t left = 0;
    for (auto f : public_goal_.facts) left += s.test(f) ? 0 : 1;
    add(item, "goals_left=" + std::to_string(left));
  }
}

formats::FeatureItem PlanFeaturizer::start_item(const planner::State& initial) {
  formats::FeatureItem item;
  add(item, "a=START");
  add_state_features(initial, item);
  if (templates_.goal_progress) last_distance_ = public_goal_distance(initial);
  return item;
}

formats::FeatureItem PlanFeaturizer::action_only_item(planner::OperatorId op) const {
  formats::FeatureItem item;
  const std::string& name = task_.op(op).name;
  if (templates_.action) add(item, "a=" + std::string(action_name_of(name)));
  if (templates_.action_args) add(item, "aa=" + name);
  if (templates_.lifted) add(item, "la=" + lifted(name));
  return item;
}

formats::FeatureItem PlanFeaturizer::step_item(const planner::State& before, planner::OperatorId op,
                                               const planner::State& after) {
  formats::FeatureItem item = action_only_item(op);
  const planner::Operator& o = task_.op(op);
  if (templates_.added || templates_.deleted) {
    if (templates_.added)
      for (auto f : o.add)
        if (!before.test(f)) {
          add(item, "add=" + task_.fact_name(f));
          if (templates_.lifted) add(item, "ladd=" + lifted(task_.fact_name(f)));
        }
    if (templates_.deleted)
      for (auto f : o.del)
        if (before.test(f) && !after.test(f)) {
          add(item, "del=" + task_.fact_name(f));
          if (templates_.lifted) add(item, "ldel=" + lifted(task_.fact_name(f)));
        }
  }
  add_state_features(after, item);
  if (templates_.goal_progress) {
    if (last_distance_ < 0) last_distance_ = public_goal_distance(before);
    const std::int64_t now = public_goal_distance(after);
    add(item, now < last_distance_ ? "hff=fell" : now == last_distance_ ? "hff=same" : "hff=rose");
    if (now == 0) add(item, "hff=zero");
    last_distance_ = now;
  }
  return item;
}

std::vector<formats::FeatureItem> PlanFeaturizer::featurize(const std::vector<planner::OperatorId>& plan) {
  std::vector<formats::FeatureItem> items;
  items.reserve(plan.size() + 1);
  planner::State s = task_.initial_state();
  items.push_back(start_item(s));
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (!task_.applicable(plan[i], s))
      throw PlanStepError(i + 1, task_.op(plan[i]).name + " is not applicable");
    planner::State next = task_.successor(plan[i], s);
    items.push_back(step_item(s, plan[i], next));
    s = std::move(next);
  }
  return items;
}

std::vector<formats::FeatureItem> PlanFeaturizer::featurize(const std::vector<std::string>& actions) {
  std::vector<planner::OperatorId> plan;
  plan.reserve(actions.size());
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const auto op = task_.find_operator(actions[i]);
    if (!op) throw PlanStepError(i + 1, actions[i] + " is not an action of the task");
    plan.push_back(*op);
  }
  return featurize(plan);
}

}  // namespace explica::stages
