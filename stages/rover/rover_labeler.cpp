#include "stages/rover/rover_labeler.hpp"

#include <algorithm>
#include <climits>
#include <optional>
#include <stdexcept>

#include "stages/measures/label_measures.hpp"
#include "stages/rover/rover_targets.hpp"

namespace explica::stages::rover {
namespace {

// The judgement of one person: how far, which tie wins.  RoverJudgement{} is the exact labeler.
class Judge {
 public:
  Judge(const RoverLayout& layout, const RoverJudgement& judgement) : layout_(layout), judgement_(judgement) {
    for (const auto& name : judgement.tie_preference) {
      if (name == kCollect) rank_.push_back(Task::collect);
      else if (name == kStore) rank_.push_back(Task::store);
      else if (name == kObserve) rank_.push_back(Task::observe);
      else throw std::invalid_argument("tie preference: unknown rover task '" + name + "' (COLLECT, STORE, OBSERVE)");
    }
    if (!rank_.empty())
      for (Task t : {Task::collect, Task::store, Task::observe})
        if (std::find(rank_.begin(), rank_.end(), t) == rank_.end()) rank_.push_back(t);
  }

  bool greedy_next() const { return judgement_.next == RoverNextGuess::greedy; }

  // Grid: path length; straight line: squared Euclidean distance (the same order, exact integers).
  int distance(int a, int b) const {
    if (judgement_.distance == RoverDistance::grid) return layout_.distance(a, b);
    const int dx = a % layout_.width - b % layout_.width, dy = a / layout_.width - b / layout_.width;
    return dx * dx + dy * dy;
  }

  // The closest targets to `cell` (all of them when several are equally close).
  std::vector<Target> closest(const std::vector<Target>& targets, int cell) const {
    int best = INT_MAX;
    for (const auto& t : targets) best = std::min(best, distance(cell, t.cell));
    std::vector<Target> result;
    for (const auto& t : targets)
      if (distance(cell, t.cell) == best) result.push_back(t);
    return result;
  }

  // The one task of `targets`; on a tie between tasks the preferred one (nullopt without a
  // preference); nullopt when `targets` is empty.
  std::optional<Task> decide(const std::vector<Target>& targets) const {
    if (targets.empty()) return std::nullopt;
    bool tie = false;
    for (const auto& t : targets) tie = tie || t.task != targets.front().task;
    if (!tie) return targets.front().task;
    for (Task preferred : rank_)
      for (const auto& t : targets)
        if (t.task == preferred) return preferred;
    return std::nullopt;
  }

  // The next task once `target` is done, from the state before it was done.
  std::optional<Task> next_task(const RoverState& before, const Target& target) const {
    const RoverState after = with_task_done(before, target);
    const auto remaining = targets_of(layout_, after);
    if (remaining.empty()) return std::nullopt;  // the current task was the last one
    return decide(closest(remaining, target.cell));
  }

  // Greedy: the task of the target closest to `cell` among the targets of `now` other than the
  // served ones; nullopt when none is left.
  std::optional<Task> greedy_next_task(const RoverState& now, int cell, const std::vector<Target>& served) const {
    std::vector<Target> remaining;
    for (const auto& t : targets_of(layout_, now)) {
      bool is_served = false;
      for (const auto& s : served) is_served = is_served || (s.cell == t.cell && s.task == t.task);
      if (!is_served) remaining.push_back(t);
    }
    return decide(closest(remaining, cell));
  }

  // Several next tasks (one per equally close served cell): the common one, else the preferred
  // one present, else nullopt.
  std::optional<Task> agree(const std::vector<std::optional<Task>>& nexts) const {
    bool all_equal = true;
    for (const auto& n : nexts) all_equal = all_equal && n == nexts.front();
    if (all_equal) return nexts.front();
    for (Task preferred : rank_)
      for (const auto& n : nexts)
        if (n == preferred) return preferred;
    return std::nullopt;
  }

 private:
  const RoverLayout& layout_;
  const RoverJudgement& judgement_;
  std::vector<Task> rank_;  // empty: ties give ∅
};

std::vector<std::string> label_of(std::optional<Task> task) {
  if (!task) return {};
  return {std::string(task_name(*task))};
}

}  // namespace

std::vector<std::string> rover_tasks() { return {std::string(kCollect), std::string(kStore), std::string(kObserve)}; }

std::vector<formats::StepLabel> label_rover_plan(const RoverLayout& layout, const std::vector<std::string>& actions,
                                                 RoverDistanceCache& cache) {
  return label_rover_plan(layout, actions, cache, RoverJudgement{});
}

std::vector<formats::StepLabel> label_rover_plan(const RoverLayout& layout, const std::vector<std::string>& actions,
                                                 RoverDistanceCache& cache, const RoverJudgement& judgement) {
  const Judge judge(layout, judgement);
  const auto states = simulate(layout, actions);
  const auto& distance = cache.distances_for(layout);
  std::vector<formats::StepLabel> labels(actions.size() + 1);

  labels[0].current = {std::string(measures::kStartLabel)};
  labels[0].next = label_of(judge.decide(judge.closest(targets_of(layout, states[0]), states[0].position)));

  for (std::size_t i = 1; i <= actions.size(); ++i) {
    const RoverState& before = states[i - 1];
    const RoverState& after = states[i];
    const int p_before = distance(before), p_after = distance(after);
    if (!makes_progress(p_before, p_after)) continue;  // (∅, ∅)

    const RoverAction action = parse_action(layout, actions[i - 1]);
    std::vector<Target> served = targets_served_in_place(layout, action);  // the targets the current task is about
    if (action.kind == RoverActionKind::navigate) {
      std::vector<Target> approached;
      for (const auto& t : targets_of(layout, before))
        if (judge.distance(action.to, t.cell) < judge.distance(action.from, t.cell)) approached.push_back(t);
      const auto closest = judge.closest(approached, action.to);
      const auto task = judge.decide(closest);
      if (!task) continue;  // no target approached, or a tie between tasks: (∅, ∅)
      for (const auto& t : closest)
        if (t.task == *task) served.push_back(t);
    }
    labels[i].current = label_of(served.front().task);
    if (judge.greedy_next()) {
      labels[i].next = label_of(judge.greedy_next_task(after, after.position, served));
      continue;
    }
    // The state the task starts from: for load/unload/observe the task is done by a_i itself.
    std::vector<std::optional<Task>> nexts;
    for (const auto& t : served) nexts.push_back(judge.next_task(before, t));
    labels[i].next = label_of(judge.agree(nexts));
  }
  return labels;
}

}  // namespace explica::stages::rover
