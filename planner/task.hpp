#pragma once
// A grounded planning task: fluent facts, operators with costs, initial state, goal.
//
// Static facts (those no operator changes) are compiled out of operators and states, but stay
// queryable through static_facts() so that a featurizer can list every atom true after a prefix.
// Printed names are lower case: facts "(at rover0 waypoint1)", operators "(navigate rover0 a b)".
//
// Typical use:
//   auto domain = planner::parse_domain(domain_text, "domain.pddl");
//   auto problem = planner::parse_problem(problem_text, "p01.pddl", domain);
//   planner::Task task = planner::ground(domain, problem);
//   State s = task.initial_state();
//   if (auto op = task.find_operator("(navigate rover0 waypoint0 waypoint1)"); op && task.applicable(*op, s))
//     s = task.successor(*op, s);
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "planner/pddl/model.hpp"
#include "planner/state.hpp"

namespace explica::planner {

struct Operator {
  std::string name;              // "(navigate rover0 waypoint0 waypoint1)"
  std::vector<FactId> pre;       // positive fluent preconditions, ascending
  std::vector<FactId> pre_neg;   // fluent facts that must be false, ascending
  std::vector<FactId> add;       // ascending; add wins over delete (PDDL semantics)
  std::vector<FactId> del;       // ascending, disjoint from add
  std::int64_t cost = 1;
};

// A set of facts to reach: the task's goal or an alternative one (e.g. the human's public goal G).
struct Goal {
  std::vector<FactId> facts;        // positive fluent goal facts
  std::vector<FactId> negated;      // fluent facts that must be false
  bool impossible = false;          // a goal atom that is statically false or unreachable
  std::vector<std::string> impossible_atoms;
};

class Task {
 public:
  // --- facts
  std::size_t num_facts() const { return fact_names_.size(); }
  const std::string& fact_name(FactId f) const { return fact_names_[static_cast<std::size_t>(f)]; }
  // Case- and whitespace-insensitive lookup of a fluent fact "(at rover0 waypoint1)".
  std::optional<FactId> find_fact(std::string_view atom) const;
  // Atoms true in every state (compiled away), sorted by name.
  const std::vector<std::string>& static_facts() const { return static_facts_; }
  bool is_static_fact(std::string_view atom) const;

  // --- operators
  std::size_t num_operators() const { return operators_.size(); }
  const Operator& op(OperatorId o) const { return operators_[static_cast<std::size_t>(o)]; }
  const std::vector<Operator>& operators() const { return operators_; }
  // Case- and whitespace-insensitive lookup of "(navigate rover0 waypoint0 waypoint1)".
  std::optional<OperatorId> find_operator(std::string_view name) const;
  // True when every action cost is 1 (no :action-costs metric or all costs 1).
  bool unit_cost() const { return unit_cost_; }

  // --- states
  State initial_state() const;
  bool applicable(OperatorId o, const State& s) const;
  State successor(OperatorId o, const State& s) const;
  void apply_in_place(OperatorId o, State& s) const;
  bool is_goal(const State& s) const { return satisfies(s, goal_); }
  bool satisfies(const State& s, const Goal& g) const;
  // Fluent atoms true in `s` (sorted by fact id); with_static adds static_facts() after them.
  std::vector<std::string> atoms(const State& s, bool with_static = false) const;

  // --- goals
  const Goal& goal() const { return goal_; }
  // A copy of this task that must reach `goal` instead (e.g. the human's public goal G).
  Task with_goal(Goal goal) const {
    Task t = *this;
    t.goal_ = std::move(goal);
    return t;
  }
  // A copy that starts in `s` (a state of this task) instead: the second leg of a plan made longer
  // by a detour (stages/candidates.hpp).
  Task with_initial_state(const State& s) const {
    Task t = *this;
    t.init_ = s.facts();
    return t;
  }
  // A copy whose operator ids come in `order` (a permutation of this task's ids: new id k is old
  // order[k]); facts, states and names are unchanged.  The searches generate successors in id
  // order and break ties FIFO, so a seeded permutation is a seeded tie-breaking (the candidates
  // stage's variants).  Throws std::invalid_argument when `order` is not a permutation.
  Task with_operator_order(const std::vector<OperatorId>& order) const;
  // Builds a goal from atoms "(p a b)"; static-true atoms are dropped, impossible ones flagged.
  Goal make_goal(const std::vector<std::string>& atoms, const std::vector<std::string>& negated_atoms = {}) const;

  // --- provenance
  const std::string& domain_name() const { return domain_name_; }
  const std::string& problem_name() const { return problem_name_; }
  const Domain& domain() const { return *domain_; }
  const Problem& problem() const { return *problem_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Canonical spelling used by the name lookups: lower case, single spaces, no space after '(' or before ')'.
  static std::string normalize_name(std::string_view text);

 private:
  friend class TaskBuilder;
  friend std::optional<Task> rename_objects(const Task& task, std::shared_ptr<const Problem> renamed);
  std::vector<std::string> fact_names_;
  std::unordered_map<std::string, FactId> fact_index_;
  std::vector<std::string> static_facts_;
  std::unordered_set<std::string> static_index_;
  std::vector<Operator> operators_;
  std::unordered_map<std::string, OperatorId> operator_index_;
  std::vector<FactId> init_;
  Goal goal_;
  bool unit_cost_ = true;
  std::string domain_name_, problem_name_;
  std::shared_ptr<const Domain> domain_;
  std::shared_ptr<const Problem> problem_;
  std::vector<std::string> warnings_;
};

// A bound on grounding's memory.  Grounding estimates the bytes of its tables as they grow (the
// reachable and static facts, every operator found with its name and fact lists, and the
// indexes over them) and stops as soon as the estimate passes the bound, before the kernel's
// out-of-memory killer would.  The estimate counts the tables, not the whole process.
struct GroundingLimits {
  std::size_t memory_mb = 0;  // 0: default_grounding_memory_mb()
};

// The bound when none is given: a quarter of physical memory, at most 4096 MB (at least 256 MB).
std::size_t default_grounding_memory_mb();

// Grounding stopped at its memory bound.  A reached limit, not bad input: `explica plan` and
// `explica validate` exit 1 on it, as for the search's own limits.
class GroundingLimitError : public std::runtime_error {
 public:
  GroundingLimitError(std::size_t limit_mb, std::size_t facts, std::size_t operators);
  std::size_t limit_mb() const { return limit_mb_; }
  std::size_t facts() const { return facts_; }
  std::size_t operators() const { return operators_; }

 private:
  std::size_t limit_mb_, facts_, operators_;
};

// Grounds by relaxed reachability: only operators whose preconditions can become true in the
// delete relaxation are kept; facts of predicates no action changes become static facts.
// Throws PddlError when a cost function value is missing, GroundingLimitError past `limits`.
Task ground(const Domain& domain, const Problem& problem, const GroundingLimits& limits = {});

// `task` for `renamed`, a problem that is task.problem() with its objects renamed: the same
// objects in the same order with the same types (domain constants keep their names), the same
// :init, :goal, function values and metric up to that renaming.  Returns nullopt when `renamed`
// is not such a renaming (nothing is assumed: every atom is compared).
//
// The result is the task ground(domain, *renamed) would build, bytes and ids alike, at a fraction
// of the cost: grounding numbers objects by declaration order and facts and operators by object
// numbers, never by name, so only the printed names, their indexes and static_facts() (sorted by
// name) change.  The permute stage's copies of a problem are such renamings, and featurize, label
// and score meet hundreds of them per source problem (stages/task_cache.hpp).  One difference:
// grounding's memory bound is not charged again (the names are the same bytes, permuted).
std::optional<Task> rename_objects(const Task& task, std::shared_ptr<const Problem> renamed);

// Convenience: parse both texts and ground.
Task load_task(std::string_view domain_text, const std::string& domain_file, std::string_view problem_text,
               const std::string& problem_file, const GroundingLimits& limits = {});
// Reads files from disk: throws formats::TextFileError (formats/text_file.hpp) "FILE: is a folder", "FILE: cannot
// read: REASON", then PddlError or GroundingLimitError as load_task.
Task load_task_files(const std::string& domain_path, const std::string& problem_path,
                     const GroundingLimits& limits = {});

}  // namespace explica::planner
