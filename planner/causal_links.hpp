#pragma once
// The causal structure of a sequential plan: which earlier step (or the initial state) provides
// each precondition of each step, which goal atoms each step's effects end up serving through
// chains of such links, and how far along the chain each goal is.  Plan-explanation tools compute
// the same links to tell a watcher why an action is there; explica's domain-independent labeler
// (stages/causal_labeler) and `explica explain` read them.
//
// Decisions (the paper has no causal links; these are the usual choices of plan explanation):
// - A link's producer is the *last achiever*: the latest earlier step that adds the fact.  In a
//   valid plan the fact then holds from that step to the consumer (no step in between deletes it
//   without adding it again), so the link is threat-free by construction.  When no earlier step
//   adds it the fact comes from the initial state (producer kInitialState).
// - Negative preconditions get no link: "x is false" is supported by whichever step deleted x,
//   which tells a watcher little; static facts (compiled out of the task) get none either.
// - The goal is a parameter (the observer's public goal G, not necessarily the robot's): a goal
//   atom's consumer is kGoal, produced by the last step that adds it, or by the initial state when
//   it held from the start and was never deleted.
// - A step *supports* a goal atom when a chain of links leads from it to that atom's goal link;
//   `distance` is the number of links on the shortest such chain (1: the step achieves the goal
//   atom itself).  A step that supports no goal atom serves nothing the watcher knows of.
#include <cstddef>
#include <limits>
#include <vector>

#include "planner/task.hpp"

namespace explica::planner {

struct CausalLink {
  static constexpr std::size_t kInitialState = std::numeric_limits<std::size_t>::max();
  static constexpr std::size_t kGoal = std::numeric_limits<std::size_t>::max() - 1;
  std::size_t producer;  // step index, or kInitialState
  std::size_t consumer;  // step index, or kGoal
  FactId fact;
};

struct GoalSupport {
  FactId goal;              // a fact of the goal given to causal_structure
  std::size_t distance;     // links on the shortest chain from the step to the goal (>= 1)
  std::size_t via;          // the step on that chain that achieves the goal atom itself
};

struct CausalStructure {
  std::vector<CausalLink> links;  // by consumer (steps in order, then the goal), then fact id
  // Per step: indexes into `links` of the links it consumes (its needs) and produces (it supports).
  std::vector<std::vector<std::size_t>> needs, supports;
  // Per step: the goal atoms it supports, ascending fact id.
  std::vector<std::vector<GoalSupport>> goals;
  // Goal atoms true initially and never touched, so no step serves them.
  std::vector<FactId> goals_from_initial_state;
};

// The causal structure of `plan` (a valid sequence of operator ids) for `goal`.  Preconditions
// that do not hold when their step is reached (an invalid plan) are linked to nothing: the caller
// validates first.  O(total preconditions x log) plus O(links x goal atoms) for the supports.
CausalStructure causal_structure(const Task& task, const std::vector<OperatorId>& plan, const Goal& goal);

}  // namespace explica::planner
