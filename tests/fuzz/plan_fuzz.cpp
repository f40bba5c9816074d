// Fuzz target: plan file text -> parse_plan_text -> validate against a fixed, built-in task (the
// heavy-blocks domain with three blocks), and explain why each of the first steps does or does
// not apply in the initial state.  A runtime_error "plan:LINE: ..." is the expected answer to a
// line that is neither a step nor a comment; a step naming an unknown action or object must come
// back as an invalid plan with a reason, never as a crash.
#include <cstdint>
#include <string>
#include <vector>

#include "planner/plan_file.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

constexpr const char* kDomain = R"((define (domain heavy-blocks)
  (:requirements :strips :typing :action-costs :negative-preconditions)
  (:types block level)
  (:constants h1 - level)
  (:predicates (on ?x ?y - block) (ontable ?x - block) (clear ?x - block) (handempty) (holding ?x - block)
               (level-of ?x - block ?l - level) (next ?l ?m - level) (tower-level ?l - level) (tower-built))
  (:functions (total-cost) - number (lift-cost ?x - block) - number)
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x) (not (level-of ?x h1))
                 (increase (total-cost) (lift-cost ?x))))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (ontable ?x) (clear ?x) (handempty) (level-of ?x h1) (increase (total-cost) 1)))
  (:action unstack :parameters (?x ?y - block ?l - level)
    :precondition (and (on ?x ?y) (clear ?x) (handempty) (level-of ?x ?l))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (handempty)) (not (level-of ?x ?l))
                 (increase (total-cost) (lift-cost ?x))))
  (:action stack :parameters (?x ?y - block ?l ?m - level)
    :precondition (and (holding ?x) (clear ?y) (level-of ?y ?l) (next ?l ?m) (not (tower-built)))
    :effect (and (not (holding ?x)) (not (clear ?y)) (on ?x ?y) (clear ?x) (handempty) (level-of ?x ?m)
                 (increase (total-cost) 1)))
  (:action declare-tower :parameters (?x - block ?l - level)
    :precondition (and (level-of ?x ?l) (tower-level ?l))
    :effect (and (tower-built) (increase (total-cost) 0)))))";

constexpr const char* kProblem = R"((define (problem fuzz-01) (:domain heavy-blocks)
  (:objects b1 b2 b3 - block h2 h3 - level)
  (:init (handempty) (tower-level h3) (= (total-cost) 0) (next h1 h2) (next h2 h3)
    (ontable b3) (level-of b3 h1) (clear b3) (ontable b2) (level-of b2 h1) (on b1 b2) (level-of b1 h2) (clear b1)
    (= (lift-cost b1) 1) (= (lift-cost b2) 1) (= (lift-cost b3) 4))
  (:goal (tower-built))
  (:metric minimize (total-cost))))";

const explica::planner::Task& task() {
  static const explica::planner::Task t = explica::planner::load_task(kDomain, "domain.pddl", kProblem, "problem.pddl");
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::planner;
  const Task& t = task();
  try {
    const std::vector<std::string> steps = parse_plan_text(explica::fuzz::as_text(data, size), "plan");
    const PlanValidation v = validate_plan(t, steps);
    (void)v.reason.size();
    const State initial = t.initial_state();
    for (std::size_t i = 0; i < steps.size() && i < 64; ++i) (void)explain_inapplicable(t, steps[i], initial);
    (void)format_plan_text(steps, v.cost, t.unit_cost());
    if (v.valid) (void)simulate(t, v.operators);
  } catch (const std::runtime_error&) {
    // parse_plan_text's documented error, "plan:LINE: ...".
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  return 0;
}
