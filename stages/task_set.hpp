#pragma once
// The task set of a domain: the labels people choose from (the paper's T; L = T ∪ {∅}, or
// L = 2^T where labels are sets), and which goal atoms each task is about.  Declared once, in a
// tasks file beside the domain (datasets/ipc/gripper/domain.tasks), and carried on every record
// as the Problem attribute "tasks" (the file's text), so that the label stage, the causal
// labeler, the panel's noise, `explica labels import`, `explica serve` and featurize all read
// the same set from the records they are given (task_set_of).
//
// The tasks file, one declaration a line ('#' starts a comment, blank lines are skipped):
//   task NAME: PREDICATE [ARG ...]     goal atoms (PREDICATE a1 a2 ...) belong to task NAME when
//                                      each ARG matches: '*' or a ?variable matches any object,
//                                      anything else must equal the object (case-insensitive).
//                                      Fewer ARGs than the atom has: the rest match anything.
//                                      A NAME may have several lines (several patterns); the
//                                      task order is the order of first appearance.
//   task NAME-$1: PREDICATE [ARG ...]  a task per object: $k in NAME is the atom's k-th argument in
//                                      upper case, so `task DELIVER-$1: at * *` gives gripper the
//                                      tasks DELIVER-BALL1, DELIVER-BALL2, ... of the balls in the
//                                      public goal (in the order of its atoms), whatever the problem
//   task NAME                          a task no goal atom maps to (people may still choose it)
//   labels: single | sets              single (default): one task per label, L = T ∪ {∅};
//                                      sets: a label is a set of tasks (L = 2^T)
// A goal atom belongs to the first task (in file order of its lines) whose pattern matches; a
// public goal atom no pattern matches belongs to no task (an action serving only it is ∅ for
// the causal labeler; say so with a catch-all line `task OTHER: *`, where the PREDICATE '*'
// matches every predicate).  Task names follow the label files' rules (formats/label_files.hpp):
// not "-", "START", nor containing '+', '>', '|', ',' or spaces; upper case by convention.
//
// Defaults (no "tasks" attribute): rover plans COLLECT, STORE, OBSERVE; heavy-blocks plans
// BUILD-TOWER; any other domain one task per predicate of the public goal's atoms, named by the
// predicate in upper case, in the order the predicates first appear in the public goal
// ((at ball1 roomb) -> task AT).  Errors in a tasks text are std::invalid_argument naming
// "SOURCE:LINE".
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"
#include "planner/pddl/model.hpp"

namespace explica::stages {

inline constexpr std::string_view kTasksAttribute = "tasks";

struct TaskPattern {
  std::string task;
  std::string predicate;          // lower case; "*" = any predicate
  std::vector<std::string> args;  // lower case; "*" = any object
  std::size_t line = 0;           // in the tasks text, for errors
};

struct TaskSet {
  // In declaration order; a template's tasks (NAME-$1) at its first line's place, once resolved.
  std::vector<std::string> names;
  std::vector<TaskPattern> patterns;   // in declaration order
  bool sets = false;                   // labels are sets of tasks (L = 2^T)
  bool declared = false;               // from a tasks text (false: a default)

  // Index into `names` of the task of a ground atom "(p a b)"; npos when none matches.
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  std::size_t task_of_atom(std::string_view atom) const;
  bool contains(std::string_view task) const;
  // The task name a pattern gives a ground atom ("" when none matches), templates instantiated.
  std::string task_name_of_atom(std::string_view atom) const;
  // Fills in the tasks of the templates from the public goal's atoms (task_set_of does this).
  void resolve(const std::vector<std::string>& public_goal);
  std::vector<std::string> templates;  // the NAME-$k of template lines, unresolved
  std::vector<std::string> order_;     // every task line's NAME as written, first appearance (for resolve)
  std::string source;                  // what parse_task_set was told the text is ("domain.tasks")
};

// Checks a parsed tasks text against the domain its atoms come from (issue 31: such lines used to
// give all-∅ labels or a task literally named DELIVER-$0): every pattern's predicate is one of the
// domain's (or '*'), gives at most as many ARGs as the predicate takes, and every $k of a template
// name is at most that arity (at most the largest arity for '*').  Throws std::invalid_argument
// "SOURCE:LINE: ..." naming the predicate, the arity and the domain.
void check_task_set(const TaskSet& tasks, const planner::Domain& domain);

// Parses a tasks text; `source` names it in errors ("domain.tasks:3: ...").  Template tasks are
// not in `names` until resolve().  Refused here (no domain needed): a name that is empty, '-',
// 'START' or has a separator; `$0` or a '$' not followed by a digit 1-9 in a name; a template
// line without a pattern; a line that is neither a task nor `labels:`.
TaskSet parse_task_set(std::string_view text, const std::string& source);

// A comma-separated list of task names ("COLLECT,STORE": `explica serve --tasks`), each name
// trimmed of surrounding spaces and checked by the same rule as a tasks file's (not empty, "-" or
// "START", no '+', '>', '|', ',' or space inside); a name given twice counts once.  Throws
// std::invalid_argument "SOURCE: task name 'A B' is ...".
TaskSet parse_task_names(std::string_view list, const std::string& source);

// The task set of a problem: its "tasks" attribute, else the defaults above.  Throws
// std::invalid_argument naming the problem for a bad attribute.
TaskSet task_set_of(const formats::Problem& problem);

// Sets (or replaces) the problem's "tasks" attribute after checking the text parses.
void attach_task_set(formats::Problem& problem, const std::string& text, const std::string& source);

}  // namespace explica::stages
