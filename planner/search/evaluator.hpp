#pragma once
// The evaluator hook: every search (EHC, GBFS, A*) asks an Evaluator for a state's value and
// preferred operators, and never knows which heuristic it is.  This is how FF-EXPD plugs in.
//
// Per-node user data.  An evaluator may return a NodeData object with each evaluation; the search
// keeps it on the node and hands it back, as parent_data, when a child of that node is
// evaluated.  A CRF-based evaluator can so keep the forward vector of the prefix on the node and
// extend it by one step for the child (O(1) per node instead of O(plan)).
//
// Writing FF-EXPD (in stages/, without touching search code):
//   struct PrefixScores : planner::NodeData { std::vector<double> forward; };
//   class ExplicableEvaluator : public planner::Evaluator {
//    public:
//     explicit ExplicableEvaluator(const planner::Task& t) : ff_(t) {}
//     void evaluate(const planner::EvaluationContext& c, planner::Evaluation& out) override {
//       ff_.evaluate(c, out);                     // h_FF and helpful actions
//       if (out.value >= planner::kInfiniteCost) return;
//       const auto* parent = static_cast<const PrefixScores*>(c.parent_data);
//       auto mine = std::make_shared<PrefixScores>(extend(parent, c.via));   // incremental CRF step
//       out.value = combine(out.value, mine, ff_.last_relaxed_plan());       // h_cost + learned term
//       out.data = std::move(mine);
//     }
//     bool provides_preferred() const override { return true; }
//     std::string name() const override { return "ff-expd"; }
//    private:
//     planner::FfEvaluator ff_;
//   };
//   planner::enforced_hill_climbing(task, evaluator, options);
// Values are integers (scale a real-valued combination, e.g. by 1000, if it needs resolution).
// An evaluator is used by one search at a time (one thread); make one per thread.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planner/heuristics/relaxed_exploration.hpp"
#include "planner/task.hpp"

namespace explica::planner {

// Base class of what an evaluator stores on a search node.
class NodeData {
 public:
  virtual ~NodeData() = default;
};

// Gives the operator sequence leading to a node (implemented by each search).
class PathSource {
 public:
  virtual ~PathSource() = default;
  // Appends the operators from the initial state to node `node` (in order) to `out`.
  virtual void append_path(std::int64_t node, std::vector<OperatorId>& out) const = 0;
};

struct EvaluationContext {
  const Task& task;
  const State& state;
  OperatorId via = kNoOperator;           // the operator that led here; kNoOperator at the root
  const NodeData* parent_data = nullptr;  // the parent's Evaluation::data; nullptr at the root
  std::int64_t g = 0;                     // cost of the path to this state
  std::size_t depth = 0;                  // number of operators on that path
  const PathSource* paths = nullptr;
  std::int64_t parent_node = -1;

  // The plan prefix leading to this state (O(depth): prefer parent_data for incremental work).
  std::vector<OperatorId> prefix() const {
    std::vector<OperatorId> out;
    if (paths && parent_node >= 0) paths->append_path(parent_node, out);
    if (via != kNoOperator) out.push_back(via);
    return out;
  }
};

struct Evaluation {
  std::int64_t value = 0;             // kInfiniteCost marks a dead end
  std::vector<OperatorId> preferred;  // helpful actions / preferred operators (applicable in the state)
  std::shared_ptr<const NodeData> data;
  void clear() {
    value = 0;
    preferred.clear();
    data.reset();
  }
};

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  // `out` arrives cleared; fill value (and preferred, data when used).
  virtual void evaluate(const EvaluationContext& context, Evaluation& out) = 0;
  virtual bool provides_preferred() const { return false; }
  virtual std::string name() const = 0;
  // FF's goal agenda (goal_agenda.hpp): enforced hill climbing evaluates towards one entry's goals
  // at a time.  An evaluator that can aim at another goal returns true and evaluates towards
  // `goal` until the next call; nullptr returns it to its own goal.  `goal` outlives that time.
  // An evaluator that returns false is searched with the whole goal (no agenda).
  virtual bool set_goal(const Goal* goal) {
    (void)goal;
    return false;
  }
  // The relaxed plan of the latest evaluation, for FF's added-goal deletion; nullptr when the
  // evaluator has none (then no state is pruned).
  virtual const RelaxedPlan* relaxed_plan() const { return nullptr; }
};

// h_FF with FF's helpful actions as preferred operators.  last_relaxed_plan() is the relaxed
// plan of the latest evaluation (for evaluators that build on it, like FF-EXPD's suffix).
class FfEvaluator : public Evaluator {
 public:
  // best_supporters: Fast Downward's h_FF (h_add supporters, cost-aware); layered: FF 2.3's
  // planning-graph extraction (unit cost), which the "ff" configuration uses on unit-cost tasks.
  enum class Extraction { best_supporters, layered };
  explicit FfEvaluator(const Task& task, std::optional<Goal> goal = std::nullopt,
                       Extraction extraction = Extraction::best_supporters);
  void evaluate(const EvaluationContext& context, Evaluation& out) override;
  bool provides_preferred() const override { return true; }
  std::string name() const override { return "ff"; }
  bool set_goal(const Goal* goal) override;
  const RelaxedPlan* relaxed_plan() const override { return &plan_; }
  const RelaxedPlan& last_relaxed_plan() const { return plan_; }

 private:
  RelaxedExploration exploration_;
  std::optional<Goal> goal_;
  const Goal* aim_ = nullptr;  // set_goal's goal; nullptr: goal_ (nullopt: the task's)
  Extraction extraction_;
  RelaxedPlan plan_;
};

class AddEvaluator : public Evaluator {
 public:
  explicit AddEvaluator(const Task& task, std::optional<Goal> goal = std::nullopt);
  void evaluate(const EvaluationContext& context, Evaluation& out) override;
  std::string name() const override { return "add"; }
  bool set_goal(const Goal* goal) override;

 private:
  RelaxedExploration exploration_;
  std::optional<Goal> goal_;
  const Goal* aim_ = nullptr;
};

class MaxEvaluator : public Evaluator {
 public:
  explicit MaxEvaluator(const Task& task, std::optional<Goal> goal = std::nullopt);
  void evaluate(const EvaluationContext& context, Evaluation& out) override;
  std::string name() const override { return "max"; }
  bool set_goal(const Goal* goal) override;

 private:
  RelaxedExploration exploration_;
  std::optional<Goal> goal_;
  const Goal* aim_ = nullptr;
};

class LmCutEvaluator : public Evaluator {
 public:
  explicit LmCutEvaluator(const Task& task, std::optional<Goal> goal = std::nullopt);
  ~LmCutEvaluator() override;
  void evaluate(const EvaluationContext& context, Evaluation& out) override;
  std::string name() const override { return "lmcut"; }
  bool set_goal(const Goal* goal) override;

 private:
  std::unique_ptr<class LmCut> lmcut_;
  std::optional<Goal> goal_;
  const Goal* aim_ = nullptr;
};

// 0 at goal states, else the smallest operator cost (admissible, uninformed): "blind" search.
class BlindEvaluator : public Evaluator {
 public:
  explicit BlindEvaluator(const Task& task);
  void evaluate(const EvaluationContext& context, Evaluation& out) override;
  std::string name() const override { return "blind"; }

 private:
  std::int64_t min_cost_ = 0;
};

// Makes a heuristic of planner/search/registry.hpp by name (ff, add, max, lmcut, blind).  Throws
// std::invalid_argument for an unknown name.
std::unique_ptr<Evaluator> make_evaluator(const std::string& name, const Task& task,
                                          std::optional<Goal> goal = std::nullopt);

}  // namespace explica::planner
