// Fuzz target: IPC plan files -> stages::import_plans (what `explica import plans` and the
// import_plans stage run on the files they read) against a fixed gripper problem imported once.
// The input is up to four plan files separated by lines "=====", each "NAME\n" then its text (a
// part without a newline is its own name and an empty file).  stages::ImportError ("FILE:LINE:
// ...") is the expected answer to a bad file; a plan it accepts must be one the validator accepts.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/import.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

constexpr const char* kDomain = R"((define (domain gripper-strips)
  (:predicates (room ?r) (ball ?b) (gripper ?g) (at-robby ?r) (at ?b ?r) (free ?g) (carry ?o ?g))
  (:action move :parameters (?from ?to)
    :precondition (and (room ?from) (room ?to) (at-robby ?from))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (at ?obj ?room) (at-robby ?room) (free ?gripper))
    :effect (and (carry ?obj ?gripper) (not (at ?obj ?room)) (not (free ?gripper))))
  (:action drop :parameters (?obj ?room ?gripper)
    :precondition (and (ball ?obj) (room ?room) (gripper ?gripper) (carry ?obj ?gripper) (at-robby ?room))
    :effect (and (at ?obj ?room) (free ?gripper) (not (carry ?obj ?gripper)))))
)";

constexpr const char* kProblem = R"((define (problem prob01) (:domain gripper-strips)
  (:objects rooma roomb ball1 ball2 left right)
  (:init (room rooma) (room roomb) (ball ball1) (ball ball2) (gripper left) (gripper right) (at-robby rooma)
         (free left) (free right) (at ball1 rooma) (at ball2 rooma))
  (:goal (and (at ball1 roomb) (at ball2 roomb))))
)";

const std::vector<explica::formats::Problem>& problems() {
  static const std::vector<explica::formats::Problem> p = [] {
    using namespace explica::stages;
    return import_problems({"domain.pddl", kDomain}, {{"prob01.pddl", kProblem}}, nullptr, {}).problems;
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica;
  std::vector<stages::SourceFile> files;
  for (const auto part : fuzz::split_parts(fuzz::as_text(data, size), "=====", 4)) {
    const auto newline = part.find('\n');
    files.push_back({std::string(part.substr(0, newline)),
                     newline == std::string_view::npos ? std::string() : std::string(part.substr(newline + 1))});
  }
  try {
    const auto plans = stages::import_plans(problems(), files);
    static const planner::Task task = planner::load_task(kDomain, "domain.pddl", kProblem, "prob01.pddl");
    for (const auto& plan : plans)
      if (plan.status == "solved" && !planner::validate_plan(task, plan.actions).valid) {
        std::fprintf(stderr, "fuzz: import_plans accepted an invalid plan %s\n", plan.plan_id.c_str());
        std::abort();
      }
  } catch (const stages::ImportError&) {
  } catch (const std::exception& e) {
    fuzz::other_exception(e);
  }
  return 0;
}
