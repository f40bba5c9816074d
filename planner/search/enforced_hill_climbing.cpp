// FF 2.3's enforced hill climbing (Hoffmann & Nebel 2001, JAIR 14, §7-8; FF 2.3's main.c and
// search.c): from the current state, breadth-first search over helpful actions until a state with
// a strictly better value (or the stage's goal) is found; commit to it and repeat.  As in FF 2.3:
//  - the goal agenda (goal_agenda.hpp): one such climb per agenda entry, each from the state the
//    previous one ended in, towards the goals of all entries so far (when the evaluator can aim at
//    them: Evaluator::set_goal);
//  - added-goal deletion: a state reached by an operator that newly adds a goal fact g is pruned
//    when its relaxed plan deletes g (the plan would have to destroy what it just achieved);
//  - the plan's states are remembered across climbs and stages, and a step that comes back to one
//    of them cuts the loop out of the plan (search.c, extract_plan_fragment);
//  - when a climb fails, a complete best-first search from the initial state for the whole goal.
#include <algorithm>

#include "planner/search/goal_agenda.hpp"
#include "planner/search/search.hpp"
#include "planner/search/search_limits_guard.hpp"
#include "planner/state_registry.hpp"
#include "planner/successor_generator.hpp"

namespace explica::planner {

namespace {

struct PlateauNode {
  StateId state = kNoState;
  std::int64_t parent = -1;
  OperatorId via = kNoOperator;
  std::int64_t g = 0;
  std::size_t depth = 0;
  std::int64_t h = 0;
  std::uint32_t preferred_begin = 0, preferred_end = 0;
  std::shared_ptr<const NodeData> data;
};

// The committed plan followed by the current breadth-first tree.
class PlateauPaths final : public PathSource {
 public:
  std::vector<OperatorId> committed;
  std::vector<PlateauNode> nodes;
  void append_path(std::int64_t node, std::vector<OperatorId>& out) const override {
    out.insert(out.end(), committed.begin(), committed.end());
    std::size_t first = out.size();
    for (auto n = node; n > 0; n = nodes[static_cast<std::size_t>(n)].parent) out.push_back(nodes[static_cast<std::size_t>(n)].via);
    std::reverse(out.begin() + static_cast<long>(first), out.end());
  }
};

// The committed plan's own states as nodes: node k is the state after its first k steps (for the
// states of the plan evaluated again: a new stage's start, a stretch after a loop was cut).
class PlanPrefixes final : public PathSource {
 public:
  explicit PlanPrefixes(const std::vector<OperatorId>& plan) : plan_(plan) {}
  void append_path(std::int64_t node, std::vector<OperatorId>& out) const override {
    out.insert(out.end(), plan_.begin(), plan_.begin() + static_cast<long>(node));
  }

 private:
  const std::vector<OperatorId>& plan_;
};

// FF 2.3's plan hash: every state the committed plan passes, with its step (-1 once cut out).
class PlanStates {
 public:
  explicit PlanStates(std::size_t num_facts) : registry_(num_facts) {}
  std::int64_t step_of(const State& s) const {
    const StateId id = registry_.find(s);
    return id == kNoState ? -1 : steps_[static_cast<std::size_t>(id)];
  }
  void set_step(const State& s, std::int64_t step) {
    bool inserted = false;
    const StateId id = registry_.insert(s, inserted);
    if (inserted) steps_.push_back(step);
    else steps_[static_cast<std::size_t>(id)] = step;
  }
  std::size_t bytes() const { return registry_.memory_bytes() + steps_.capacity() * sizeof(std::int64_t); }

 private:
  StateRegistry registry_;
  std::vector<std::int64_t> steps_;
};

class HillClimbing {
 public:
  HillClimbing(const Task& task, Evaluator& evaluator, const EhcOptions& options)
      : task_(task),
        evaluator_(evaluator),
        options_(options),
        guard_(options.limits),
        successors_(task),
        seen_(task.num_facts()),
        prefixes_(paths_.committed),
        plan_states_(task.num_facts()),
        is_goal_fact_(task.num_facts(), 0),
        helpful_only_(options.helpful_actions_only && evaluator.provides_preferred()) {
    for (FactId f : task.goal().facts) is_goal_fact_[static_cast<std::size_t>(f)] = 1;
  }

  SearchResult run();

 private:
  enum class Climb { reached, failed, limit };
  std::vector<Goal> stages() const;
  void evaluate_current();
  Climb climb(const Goal& stage);
  // One breadth-first search from the current state; the index of a better node, or -1.
  std::int64_t search_plateau(const Goal& stage, bool& too_large, bool& limit);
  bool pruned_by_added_goal_deletion(OperatorId via, const State& before) const;
  void commit(std::int64_t found, const Goal& stage);
  bool cut_loop(std::int64_t found, const Goal& stage);
  SearchResult done(SearchStatus status);

  const Task& task_;
  Evaluator& evaluator_;
  const EhcOptions& options_;
  detail::LimitGuard guard_;
  SearchResult result_;
  SuccessorGenerator successors_;
  StateRegistry seen_;
  PlateauPaths paths_;
  PlanPrefixes prefixes_;
  PlanStates plan_states_;
  std::vector<char> is_goal_fact_;
  const bool helpful_only_;
  std::vector<OperatorId> pool_, applicable_;
  Evaluation eval_;
  // The current state: its evaluation towards the stage's goal, and the evaluator's data of every
  // state of the committed plan (the parents of a re-evaluated stretch).
  State current_;
  PlateauNode current_node_;
  std::vector<OperatorId> current_preferred_;
  std::vector<std::shared_ptr<const NodeData>> plan_data_;
  std::vector<std::int64_t> plan_g_;
  std::string failure_;
};

SearchResult HillClimbing::done(SearchStatus status) {
  result_.status = status;
  result_.counters = guard_.counters;
  result_.counters.wall_seconds = guard_.elapsed();
  evaluator_.set_goal(nullptr);
  return result_;
}

// The agenda's stages, each the goals of its entry and every earlier one; the last is the whole
// goal (negated facts too).  One stage when the agenda is off or the evaluator cannot aim.
std::vector<Goal> HillClimbing::stages() const {
  const Goal& goal = task_.goal();
  std::vector<std::vector<FactId>> entries;
  if (options_.techniques.goal_agenda && evaluator_.set_goal(nullptr)) entries = goal_agenda(task_, goal);
  std::vector<Goal> out;
  Goal stage;
  for (std::size_t k = 0; k + 1 < entries.size(); ++k) {
    stage.facts.insert(stage.facts.end(), entries[k].begin(), entries[k].end());
    out.push_back(stage);
  }
  if (!entries.empty()) stage.facts.insert(stage.facts.end(), entries.back().begin(), entries.back().end());
  else stage.facts = goal.facts;
  stage.negated = goal.negated;
  stage.impossible = goal.impossible;
  stage.impossible_atoms = goal.impossible_atoms;
  out.push_back(std::move(stage));
  return out;
}

// Evaluates the current state (the committed plan's last) with the evaluator's present goal.
void HillClimbing::evaluate_current() {
  const std::size_t len = paths_.committed.size();
  eval_.clear();
  EvaluationContext ctx{task_, current_, len ? paths_.committed.back() : kNoOperator,
                        len ? plan_data_[len - 1].get() : nullptr, plan_g_[len], len, &prefixes_,
                        static_cast<std::int64_t>(len) - 1};
  evaluator_.evaluate(ctx, eval_);
  ++guard_.counters.evaluations;
  current_node_ = PlateauNode{kNoState, -1, kNoOperator, plan_g_[len], len, eval_.value, 0, 0, std::move(eval_.data)};
  current_preferred_ = eval_.preferred;
  plan_data_[len] = current_node_.data;
}

bool HillClimbing::pruned_by_added_goal_deletion(OperatorId via, const State& before) const {
  if (!options_.techniques.added_goal_deletion) return false;
  const RelaxedPlan* relaxed = evaluator_.relaxed_plan();
  if (!relaxed) return false;
  // FF 2.3 (search.c, result_to_dest) remembers one new goal per step: the last goal fact the
  // operator adds that was false; here the last in fact-id order.
  FactId added = -1;
  for (FactId f : task_.op(via).add)
    if (is_goal_fact_[static_cast<std::size_t>(f)] && !before.test(f)) added = f;
  if (added < 0) return false;
  for (OperatorId o : relaxed->operators) {
    const auto& del = task_.op(o).del;
    if (std::binary_search(del.begin(), del.end(), added)) return true;
  }
  return false;
}

std::int64_t HillClimbing::search_plateau(const Goal& stage, bool& too_large, bool& limit) {
  // FF forgets the states of a breadth-first search when it ends.
  seen_ = StateRegistry(task_.num_facts());
  paths_.nodes.clear();
  pool_.assign(current_preferred_.begin(), current_preferred_.end());
  bool inserted = false;
  current_node_.state = seen_.insert(current_, inserted);
  current_node_.preferred_begin = 0;
  current_node_.preferred_end = static_cast<std::uint32_t>(pool_.size());
  paths_.nodes.push_back(current_node_);
  const std::uint64_t evaluations_before = guard_.counters.evaluations;
  State state, next;
  for (std::size_t i = 0; i < paths_.nodes.size(); ++i) {
    if (options_.max_plateau_evaluations && guard_.counters.evaluations - evaluations_before >= options_.max_plateau_evaluations) {
      too_large = true;
      return -1;
    }
    if (auto why = guard_.exceeded(seen_.memory_bytes() + paths_.nodes.capacity() * sizeof(PlateauNode) +
                                   pool_.capacity() * 4 + plan_states_.bytes())) {
      result_.limit_reached = *why;
      limit = true;
      return -1;
    }
    ++guard_.counters.expansions;
    seen_.get(paths_.nodes[i].state, state);
    if (helpful_only_) {
      applicable_.assign(pool_.begin() + paths_.nodes[i].preferred_begin, pool_.begin() + paths_.nodes[i].preferred_end);
    } else {
      successors_.applicable(state, applicable_);
    }
    for (OperatorId o : applicable_) {
      if (!task_.applicable(o, state)) continue;  // a careless evaluator's preferred operator
      next = state;
      task_.apply_in_place(o, next);
      ++guard_.counters.generated;
      StateId id = seen_.insert(next, inserted);
      if (!inserted) continue;
      const PlateauNode& parent = paths_.nodes[i];
      eval_.clear();
      EvaluationContext ctx{task_, next, o, parent.data.get(), parent.g + task_.op(o).cost, parent.depth + 1, &paths_,
                            static_cast<std::int64_t>(i)};
      evaluator_.evaluate(ctx, eval_);
      ++guard_.counters.evaluations;
      if (eval_.value >= kInfiniteCost || pruned_by_added_goal_deletion(o, state)) continue;
      PlateauNode child{id, static_cast<std::int64_t>(i), o, ctx.g, ctx.depth, eval_.value,
                        static_cast<std::uint32_t>(pool_.size()), 0, std::move(eval_.data)};
      pool_.insert(pool_.end(), eval_.preferred.begin(), eval_.preferred.end());
      child.preferred_end = static_cast<std::uint32_t>(pool_.size());
      const bool better = eval_.value < current_node_.h || task_.satisfies(next, stage);
      paths_.nodes.push_back(std::move(child));
      if (better) return static_cast<std::int64_t>(paths_.nodes.size() - 1);
    }
  }
  return -1;
}

// FF 2.3's loop removal: the node nearest the found one whose state the plan already passes (the
// breadth-first root at the latest) is where the new stretch starts; the plan after that state
// is cut.  When the cut changes the path (not just where the search began), the kept stretch is
// evaluated again along the shorter plan, for evaluators whose values depend on the path, and the
// cut is taken only if the end is still better than the state the search began in.  Returns
// whether it cut.
bool HillClimbing::cut_loop(std::int64_t found, const Goal& stage) {
  std::int64_t n = found;
  std::int64_t step = -1;
  State s;
  for (; n > 0; n = paths_.nodes[static_cast<std::size_t>(n)].parent) {
    seen_.get(paths_.nodes[static_cast<std::size_t>(n)].state, s);
    if ((step = plan_states_.step_of(s)) >= 0) break;
  }
  if (n == 0) return false;
  std::vector<std::int64_t> stretch;  // the nodes after the state on the plan, in order
  for (auto m = found; m != n; m = paths_.nodes[static_cast<std::size_t>(m)].parent) stretch.push_back(m);
  std::reverse(stretch.begin(), stretch.end());
  const std::vector<OperatorId> old_plan = paths_.committed;
  const auto old_data = plan_data_;
  const auto old_g = plan_g_;
  const State old_current = current_;
  const PlateauNode old_node = current_node_;
  const std::vector<OperatorId> old_preferred = current_preferred_;
  paths_.committed.resize(static_cast<std::size_t>(step));
  plan_data_.resize(static_cast<std::size_t>(step) + 1);
  plan_g_.resize(static_cast<std::size_t>(step) + 1);
  current_ = s;
  evaluate_current();
  for (std::int64_t m : stretch) {
    const PlateauNode& node = paths_.nodes[static_cast<std::size_t>(m)];
    paths_.committed.push_back(node.via);
    plan_g_.push_back(plan_g_.back() + task_.op(node.via).cost);
    plan_data_.emplace_back();
    task_.apply_in_place(node.via, current_);
    evaluate_current();
  }
  if (current_node_.h >= old_node.h && !task_.satisfies(current_, stage)) {
    paths_.committed = old_plan;  // the shorter plan is no better here: keep the one searched
    plan_data_ = old_data;
    plan_g_ = old_g;
    current_ = old_current;
    current_node_ = old_node;
    current_preferred_ = old_preferred;
    return false;
  }
  // The states the cut removed leave the plan; those of the new stretch join it.
  State t = task_.initial_state();
  for (std::size_t k = 0; k < old_plan.size(); ++k) {
    task_.apply_in_place(old_plan[k], t);
    if (k + 1 > static_cast<std::size_t>(step)) plan_states_.set_step(t, -1);
  }
  t = s;
  for (std::size_t k = static_cast<std::size_t>(step); k < paths_.committed.size(); ++k) {
    task_.apply_in_place(paths_.committed[k], t);
    plan_states_.set_step(t, static_cast<std::int64_t>(k) + 1);
  }
  return true;
}

void HillClimbing::commit(std::int64_t found, const Goal& stage) {
  if (cut_loop(found, stage)) return;
  std::vector<std::int64_t> stretch;
  for (auto n = found; n > 0; n = paths_.nodes[static_cast<std::size_t>(n)].parent) stretch.push_back(n);
  State t = current_;
  for (auto it = stretch.rbegin(); it != stretch.rend(); ++it) {
    const PlateauNode& node = paths_.nodes[static_cast<std::size_t>(*it)];
    paths_.committed.push_back(node.via);
    task_.apply_in_place(node.via, t);
    plan_states_.set_step(t, static_cast<std::int64_t>(paths_.committed.size()));
    plan_g_.push_back(node.g);
    plan_data_.push_back(node.data);
  }
  PlateauNode& chosen = paths_.nodes[static_cast<std::size_t>(found)];
  current_ = t;
  current_preferred_.assign(pool_.begin() + chosen.preferred_begin, pool_.begin() + chosen.preferred_end);
  current_node_ = std::move(chosen);
}

HillClimbing::Climb HillClimbing::climb(const Goal& stage) {
  while (!task_.satisfies(current_, stage)) {
    bool too_large = false, limit = false;
    const std::int64_t found = search_plateau(stage, too_large, limit);
    if (limit) return Climb::limit;
    if (found < 0) {
      failure_ = "enforced hill climbing failed at h=" + std::to_string(current_node_.h) +
                 (too_large ? " (plateau evaluation budget)" : "");
      return Climb::failed;
    }
    commit(found, stage);
  }
  return Climb::reached;
}

SearchResult HillClimbing::run() {
  current_ = task_.initial_state();
  plan_states_.set_step(current_, 0);
  plan_data_.assign(1, nullptr);
  plan_g_.assign(1, 0);
  // The initial state towards the whole goal first: its value is initial_h, and a relaxed dead
  // end there proves the task unsolvable.
  evaluator_.set_goal(nullptr);
  evaluate_current();
  result_.initial_h = current_node_.h;
  if (current_node_.h >= kInfiniteCost) return done(SearchStatus::unsolvable);
  const std::vector<Goal> goals = stages();
  for (std::size_t k = 0; k < goals.size(); ++k) {
    if (goals.size() > 1) {
      evaluator_.set_goal(&goals[k]);
      evaluate_current();
    }
    if (current_node_.h >= kInfiniteCost) {
      failure_ = "enforced hill climbing met a dead end at goal agenda entry " + std::to_string(k + 1);
      break;
    }
    const Climb c = climb(goals[k]);
    if (c == Climb::limit) return done(SearchStatus::limit);
    if (c == Climb::failed) break;
    if (k + 1 == goals.size()) {
      result_.plan = paths_.committed;
      result_.cost = 0;
      for (OperatorId o : result_.plan) result_.cost += task_.op(o).cost;
      return done(SearchStatus::solved);
    }
  }
  evaluator_.set_goal(nullptr);
  if (!options_.fallback) {
    result_.note = failure_;
    // Incomplete: failing EHC proves nothing, so it is a limit, not unsolvability.
    result_.limit_reached = "ehc-failed";
    return done(SearchStatus::limit);
  }
  // FF 2.3's best-first search (search.c, do_best_first_search): greedy on h over every applicable
  // action, ties first-in first-out, no helpful actions.
  GbfsOptions fallback;
  fallback.limits = options_.limits;
  fallback.use_preferred = false;
  SearchResult r = detail::greedy_best_first(task_, evaluator_, fallback, guard_);
  r.note = failure_ + "; best-first search from the start";
  r.initial_h = result_.initial_h;
  return r;
}

}  // namespace

SearchResult enforced_hill_climbing(const Task& task, Evaluator& evaluator, const EhcOptions& options) {
  HillClimbing climbing(task, evaluator, options);
  return climbing.run();
}

}  // namespace explica::planner
