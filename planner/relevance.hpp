#pragma once
// The part of a task that can matter for reaching its goal: Fast Downward's translator keeps
// only the variables the goal depends on in the causal graph and the operators that change them
// (its "25 of 44 variables necessary, 111 of 144 operators necessary" on rovers p05); this is the
// same analysis over STRIPS facts.  A fact is relevant when it is in the goal (true or false) or
// in a precondition (true or false) of a relevant operator; an operator is relevant when it
// changes a relevant fact (adds one it does not require, or deletes one it does not require false).  Why it is safe for optimal search: the relevant operators'
// preconditions and the goal read relevant facts only, and only relevant operators change them,
// so dropping the other operators from a plan leaves a plan at no higher cost, and two states
// that differ in irrelevant facts have the same plans.  A* (best_first.cpp) searches the
// projection: irrelevant operators are not applied and irrelevant facts are cleared, so states
// that differ only there are one state (rovers p05: 183,404 -> ~70,000 expansions).
#include <cstddef>
#include <vector>

#include "planner/state.hpp"
#include "planner/task.hpp"

namespace explica::planner {

struct Relevance {
  std::vector<char> operators;  // by OperatorId: 1 when relevant
  State fact_mask;              // the relevant facts' bits
  std::size_t relevant_operators = 0, relevant_facts = 0, fact_count = 0;
  bool everything() const { return relevant_operators == operators.size(); }
  // Nothing to prune: every operator and every fact is relevant (blocks, gripper).
  bool prunes_nothing() const { return everything() && relevant_facts == fact_count; }
  bool keeps(OperatorId o) const { return operators[static_cast<std::size_t>(o)] != 0; }
  // Clears the irrelevant facts of `s` (a state of the task).
  void project(State& s) const {
    auto& w = s.words();
    const auto& m = fact_mask.words();
    for (std::size_t i = 0; i < w.size(); ++i) w[i] &= m[i];
  }
};

// The relevant part of `task` for its own goal.
Relevance relevance(const Task& task);

}  // namespace explica::planner
