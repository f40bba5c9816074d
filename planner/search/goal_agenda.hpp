#pragma once
// FF 2.3's goal agenda (Hoffmann & Nebel 2001, JAIR 14, §8.1; Koehler & Hoffmann 2000, JAIR 12):
// the goal facts split into a sequence of entries that enforced hill climbing reaches one after
// another, each from the state where the previous one ended, towards the goals of every entry so
// far.
//
// The ordering is the approximate reasonable ordering ≤_h of Koehler & Hoffmann, as FF 2.3
// computes it from the grounded operators only (no search):
//   False(g)   the facts every achiever of g deletes (false right after g is achieved);
//   g' ≤_h g   g' cannot be achieved, even in a relaxed one-step look-back, without an operator that
//              deletes g or needs a fact of False(g): every achiever of g' is such an operator, or
//              needs a precondition whose every achiever is one.  Then g' should come before g.
// The relation is closed transitively; each goal's degree is (goals ordered before it) − (goals
// ordered after it); goals are ordered by ascending degree (stable), those in no ordering at all
// last; consecutive goals of one degree form one entry, and the unordered goals one last entry.
//
// Decisions where FF 2.3 is silent for explica's tasks: negated goal facts take no part in the
// ordering and belong to the last entry (EHC's last stage is the task's whole goal); negative
// preconditions are ignored, as the delete relaxation does.  Deterministic: the result depends only
// on the task (goal facts in the goal's order, operators in id order).
#include <vector>

#include "planner/task.hpp"

namespace explica::planner {

// The entries, in the order to reach them; every positive goal fact of `goal` is in exactly one.
// A goal with no facts gives no entries.
std::vector<std::vector<FactId>> goal_agenda(const Task& task, const Goal& goal);

// g' ≤_h g for every pair of `goal`'s facts before the closure: ordered[j][i] is true when
// goal.facts[j] should come before goal.facts[i] (for tests and for reading an agenda).
std::vector<std::vector<char>> reasonable_orderings(const Task& task, const Goal& goal);

}  // namespace explica::planner
