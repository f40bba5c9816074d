// Fuzz target: a PDDL domain and problem in one input -> parse both -> ground.
// The input is the domain text, a line that is exactly ";; ==== problem ====" (a PDDL comment,
// so a seed stays a readable PDDL file), then the problem text.  Grounding is tried only when
// the number of candidate groundings is small (objects^parameters summed over actions), so
// that a large but valid task does not read as a hang: the fuzzer looks for crashes, not for
// slow tasks.  PddlError (file:line:column) is the expected answer to a broken input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "planner/pddl/model.hpp"
#include "planner/pddl/problem_writer.hpp"
#include "planner/pddl/sexpr.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

constexpr double kMaxGroundings = 20000;

double candidate_groundings(const explica::planner::Domain& domain, const explica::planner::Problem& problem) {
  const double objects = static_cast<double>(problem.objects.size() + domain.constants.size());
  double total = 0;
  for (const auto& action : domain.actions) total += std::pow(std::max(objects, 1.0), action.parameters.size());
  return total;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::planner;
  const auto parts = explica::fuzz::split_parts(explica::fuzz::as_text(data, size), ";; ==== problem ====", 2);
  try {
    const Domain domain = parse_domain(parts[0], "domain.pddl");
    if (parts.size() < 2) return 0;
    const Problem problem = parse_problem(parts[1], "problem.pddl", domain);
    // The problem printed back must parse again (the permute stage relies on it).
    const std::string rewritten = write_problem(problem);
    try {
      (void)parse_problem(rewritten, "rewritten.pddl", domain);
    } catch (const PddlError& e) {
      std::fprintf(stderr, "fuzz: write_problem output does not parse: %s\n%s\n", e.what(), rewritten.c_str());
      std::abort();
    }
    if (candidate_groundings(domain, problem) > kMaxGroundings) return 0;
    const Task task = ground(domain, problem);
    const State initial = task.initial_state();
    (void)task.atoms(initial, true);
    (void)task.is_goal(initial);
    (void)validate_plan(task, {});
    if (task.num_operators() > 0) (void)validate_plan(task, {task.op(0).name});
  } catch (const PddlError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  return 0;
}
