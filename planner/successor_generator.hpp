#pragma once
// Lists the operators applicable in a state.  Operators are bucketed by one positive precondition
// (their rarest), so a state visits only the buckets of the facts it holds; the result is sorted by
// operator id so that every search sees successors in one canonical order.
#include <vector>

#include "planner/task.hpp"

namespace explica::planner {

class SuccessorGenerator {
 public:
  explicit SuccessorGenerator(const Task& task);
  // Replaces `out` with the applicable operators of `s`, ascending.
  void applicable(const State& s, std::vector<OperatorId>& out) const;

 private:
  const Task& task_;
  std::vector<std::vector<OperatorId>> by_fact_;
  std::vector<OperatorId> always_checked_;  // operators without positive preconditions
};

}  // namespace explica::planner
