#pragma once
// The import stages: a user's own PDDL problems and IPC plan files as Problem and Plan records
// (issue 22), so that the pipeline runs on any domain the planner reads.  Pure functions: the
// adapters (pipelines/stage_adapters/import_adapters.cpp) and `explica import` read the files and
// hand their names and texts here; nothing here opens a file.  Every file is parsed and checked
// before anything is returned, so a bad file leaves no partial output.  Errors are ImportError,
// "FILE:LINE[:COLUMN]: what" (exit 2 in the commands).
//
// import_problems, for each problem file:
//   - parsed against the domain (planner/pddl) and its (:domain NAME) the domain's name: a problem
//     of another domain is an error here (the parser alone only warns);
//   - every argument of an :init or :goal atom an object of the type the predicate declares
//     (the parser checks names and arities, not types);
//   - grounded (planner::ground), so that a problem that imports also plans;
//   - problem_id: the file name without its last extension ("prob01.pddl" -> "prob01"), or with
//     id_from = Name the problem's own (problem NAME).  Two files with one id: an error naming
//     both.  group_id = problem_id (each file is its own source problem; the permuted copies made
//     later share it), unless the observer manifest gives one;
//   - public_goal (G, what the observer knows): the positive goal atoms in goal order, unless
//     the manifest lists a subset; hidden_goal: the other positive goal atoms.  A negated goal
//     literal stays in problem_pddl (the robot's G') and in neither list (Problem records hold
//     atoms);
//   - domain_name, domain_pddl and problem_pddl: the parsed name and the texts as read; seed 0;
//     attributes "import.problem_file" = the file's name without its folder (so the bytes do not
//     depend on where the files lie) and, with a manifest, "import.manifest" likewise.
//   Records come in the order of the files given (the commands and the stage sort them by name).
//
// The observer manifest (JSON; every key checked, unknown keys are errors):
//   {"problems": [{"problem_id": "prob01", "public_goal": ["(at ball1 roomb)"], "group_id": "g1"}]}
//   public_goal: atoms of that problem's goal (any case or spacing), the subset G the observer
//   knows; group_id optional.  An entry for an id not imported, an atom not in the goal, a
//   repeated entry: errors at the manifest's line.  Problems it does not list keep their whole
//   goal public.  "name" and "description" may hold free text.
//
// import_plans, each plan file matched to a problem by its name:
//   PROBLEM.plan  or PROBLEM.soln              one plan of PROBLEM        plan_id PROBLEM/import
//   PROBLEM.TAG.plan or PROBLEM.TAG.soln       several (TAG: 1, 2, opt)   plan_id PROBLEM/import.TAG
//   PROBLEM is a problem_id of the problems input (the longest that fits, when ids hold dots).  A
//   file that matches no problem, or two files for one plan_id (p.plan and p.soln), are errors
//   naming them.  Each plan is validated against its problem's task as `explica validate` does
//   (planner/validator.hpp): a step that cannot be applied is "FILE:LINE: step K (a b):
//   precondition (p a) does not hold"; unmet goals "FILE:LINE: goal not reached ...", LINE that of
//   the last step; a "; cost = N" comment that is not the plan's cost is an error at its line.
//   Plan records as the solve stage writes them: status "solved", the steps as the task names its
//   operators, the task's cost, statistics 0, planner "import:FILE" (FILE without its folder).
//   Order: the problems' order, then untagged, numeric tags by value, other tags by name.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages {

class ImportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file as the caller read it: `name` is how messages name it (a path), `text` its bytes.
struct SourceFile {
  std::string name;
  std::string text;
};

enum class ProblemIdFrom { FileName, ProblemName };

struct ImportProblemsParameters {
  ProblemIdFrom id_from = ProblemIdFrom::FileName;
  std::size_t grounding_memory_mb = 0;  // planner::GroundingLimits (0 = its default)
};

struct ImportedProblems {
  std::vector<formats::Problem> problems;
  std::vector<std::string> warnings;  // the parser's "file:line:column: warning: ..."
};

// `manifest` may be null (no observer manifest).
ImportedProblems import_problems(const SourceFile& domain, const std::vector<SourceFile>& problems,
                                 const SourceFile* manifest, const ImportProblemsParameters& parameters);

// The problem_id a file name gives (without folder and last extension).
std::string problem_id_of_file(const std::string& file_name);

std::vector<formats::Plan> import_plans(const std::vector<formats::Problem>& problems,
                                        const std::vector<SourceFile>& plan_files);

// Whether a file name is a plan file's (ends in .plan or .soln): what `--dir` takes.
bool is_plan_file_name(const std::string& file_name);

}  // namespace explica::stages
