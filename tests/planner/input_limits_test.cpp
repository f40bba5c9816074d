// The planner's readers on hostile or sloppy input: bounded nesting and names, control bytes,
// repeated declarations (identical: a warning; conflicting: an error), plan-file lines, and the
// memory bound of grounding.  Each case ends in a message with file:line:column, never a crash.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "planner/pddl/model.hpp"
#include "planner/plan_file.hpp"
#include "planner/task.hpp"

namespace explica::planner {
namespace {

using ::testing::HasSubstr;
using namespace std::string_literals;

std::string domain_error(const std::string& text) {
  try {
    parse_domain(text, "d.pddl");
  } catch (const PddlError& e) {
    return e.what();
  }
  return "no error";
}

std::string problem_error(const std::string& domain, const std::string& problem) {
  try {
    Domain d = parse_domain(domain, "d.pddl");
    parse_problem(problem, "p.pddl", d);
  } catch (const PddlError& e) {
    return e.what();
  }
  return "no error";
}

std::string plan_error(const std::string& text) {
  try {
    parse_plan_text(text, "x.plan");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(PddlLimits, DeepNestingIsAnErrorWithPositionNotACrash) {
  // A million levels would overflow any stack if the reader recursed without bound.
  const std::string deep = "(define (domain d)\n (:predicates (p))\n (:action a :parameters () :precondition " +
                           std::string(1000000, '(') + std::string(1000000, ')') + " :effect (p)))";
  const std::string what = domain_error(deep);
  EXPECT_THAT(what, HasSubstr("d.pddl:3:"));
  EXPECT_THAT(what, HasSubstr("nesting deeper than 256"));
  // Nesting within the bound (and in conditions, (and (and ...)), which recurse too) still loads.
  std::string nested = "(p)";
  for (int k = 0; k < 200; ++k) nested = "(and " + nested + ")";
  Domain d = parse_domain("(define (domain d) (:predicates (p)) (:action a :parameters () :precondition " + nested +
                              " :effect (not (p))))",
                          "d.pddl");
  EXPECT_EQ(d.actions.at(0).precondition.size(), 1u);
}

TEST(PddlLimits, NulAndControlBytesAreErrorsWithPosition) {
  std::string text = "(define (domain d)\n  (:predicates (p))\n  (:action a :parameters () :effect (p)))";
  std::string with_nul = text;
  with_nul.insert(with_nul.find("(p))"), 1, '\0');
  EXPECT_THAT(domain_error(with_nul), HasSubstr("d.pddl:2:16: NUL byte (0x00)"));
  std::string with_escape = text;
  with_escape.insert(with_escape.find("(p))") + 1, "\x1b");
  EXPECT_THAT(domain_error(with_escape), HasSubstr("d.pddl:2:17: control byte (0x1b)"));
  EXPECT_THAT(domain_error("; comment \x01\n" + text), HasSubstr("d.pddl:1:11: control byte (0x01)"));
  // Tabs, CR LF line ends and form feeds are whitespace.
  EXPECT_EQ(domain_error("(define\t(domain d)\r\n\f(:predicates (p)))"), "no error");
  EXPECT_EQ(domain_error("\xEF\xBB\xBF(define (domain d) (:predicates (p)))"), "no error");  // UTF-8 byte order mark
}

TEST(PddlLimits, OverlongNameIsAnError) {
  const std::string what = domain_error("(define (domain d)\n (:predicates (" + std::string(5000, 'p') + ")))");
  EXPECT_THAT(what, HasSubstr("d.pddl:2:16: name longer than 4096 characters"));
}

TEST(PddlLimits, ActionCostsBeyondIntRangeAreRefused) {
  const std::string what = domain_error(
      "(define (domain d) (:requirements :action-costs) (:predicates (p)) (:functions (total-cost) - number)\n"
      " (:action a :parameters () :precondition (p) :effect (and (p) (increase (total-cost) 99999999999999999999))))");
  EXPECT_THAT(what, HasSubstr("d.pddl:2:"));
  EXPECT_THAT(what, HasSubstr("non-negative integer action cost up to 2147483647"));
}

// The rover domain of a published human-robot teaming study declares (is-in ?x ?loc) three times.
const std::string kRepeatedDomain =
    "(define (domain d) (:requirements :typing)\n"
    " (:types loc thing - object loc - object)\n"
    " (:constants home - loc home - loc)\n"
    " (:predicates (is-in ?x - thing ?l - loc)\n"
    "   (is-in ?y - thing ?m - loc) (free ?l - loc))\n"
    " (:action move :parameters (?x - thing ?a ?b - loc) :precondition (is-in ?x ?a) :effect (and (not (is-in ?x ?a)) (is-in ?x ?b)))\n"
    " (:action MOVE :parameters (?x - thing ?a ?b - loc)  :precondition (is-in ?x ?a) :effect (and (not (is-in ?x ?a)) (is-in ?x ?b))))";

TEST(PddlLimits, IdenticalRedeclarationsWarnWithLocationAndLoad) {
  Domain d = parse_domain(kRepeatedDomain, "d.pddl");
  EXPECT_EQ(d.predicates.size(), 2u);
  EXPECT_EQ(d.actions.size(), 1u);
  EXPECT_EQ(d.constants.size(), 1u);
  ASSERT_EQ(d.warnings.size(), 4u) << ::testing::PrintToString(d.warnings);
  EXPECT_THAT(d.warnings[0], HasSubstr("d.pddl:2:29: warning: type 'loc' declared again, identically (first at d.pddl:2:10)"));
  EXPECT_THAT(d.warnings[1], HasSubstr("d.pddl:3:25: warning: constant 'home' declared again, identically (first at d.pddl:3:14)"));
  EXPECT_THAT(d.warnings[2], HasSubstr("d.pddl:5:4: warning: predicate 'is-in' declared again, identically (first at d.pddl:4:15)"));
  EXPECT_THAT(d.warnings[3], HasSubstr("d.pddl:7:11: warning: action 'move' declared again, identically"));
  Problem p = parse_problem(
      "(define (problem p) (:domain d) (:objects r - thing a b - loc r - thing)\n"
      " (:init (is-in r a)) (:goal (is-in r b)))",
      "p.pddl", d);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_THAT(p.warnings[0], HasSubstr("p.pddl:1:63: warning: object 'r' declared again, identically"));
  EXPECT_EQ(p.objects.size(), 4u);  // home, r, a, b
}

TEST(PddlLimits, ConflictingRedeclarationsAreErrorsNamingBothPlaces) {
  EXPECT_THAT(domain_error("(define (domain d)\n (:predicates (at ?x)\n  (at ?x ?y)))"),
              HasSubstr("d.pddl:3:3: predicate 'at' declared again with parameters (object object) (was (object)) "
                        "(first declared at d.pddl:2:15)"));
  EXPECT_THAT(domain_error("(define (domain d) (:types a b - object)\n (:predicates (at ?x - a)\n  (at ?x - b)))"),
              HasSubstr("d.pddl:3:3: predicate 'at' declared again with parameters (b) (was (a))"));
  // A type listed again under another parent has both, as Fast Downward reads it (issue 24):
  // not a conflict any more; the parents and their cycles are either_types_test.cpp's.
  EXPECT_THAT(domain_error("(define (domain d) (:types a - b\n b - a))"), HasSubstr("is its own ancestor"));
  EXPECT_THAT(domain_error("(define (domain d) (:types a b)\n (:constants c - a\n c - b))"),
              HasSubstr("d.pddl:3:2: constant 'c' declared again with type 'b' (was 'a')"));
  EXPECT_THAT(domain_error("(define (domain d) (:predicates (p))\n (:action a :parameters () :precondition (p) :effect (not (p)))\n"
                           " (:action a :parameters () :precondition (p) :effect (p)))"),
              HasSubstr("d.pddl:3:11: action 'a' declared again with a different definition (first declared at d.pddl:2:2)"));
  EXPECT_THAT(domain_error("(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x ?x) :effect (p ?x)))"),
              HasSubstr("d.pddl:2:29: parameter '?x' of action 'a' declared twice"));
  const std::string typed = "(define (domain d) (:types a b) (:predicates (p ?x)))";
  EXPECT_THAT(problem_error(typed, "(define (problem p) (:domain d) (:objects o - a\n o - b) (:goal (p o)))"),
              HasSubstr("p.pddl:2:2: object 'o' declared again with type 'b' (was 'a')"));
  EXPECT_THAT(problem_error("(define (domain d) (:predicates (p)) (:functions (c)))",
                            "(define (problem p) (:domain d) (:init (= (c) 1)\n (= (c) 2)) (:goal (p)))"),
              HasSubstr("p.pddl:2:2: function value (c) given twice, as 1 and 2"));
}

TEST(PlanFileLines, MalformedLinesNameLineAndColumn) {
  EXPECT_THAT(plan_error("(a b)\n(a b\n"), HasSubstr("x.plan:2:1: missing ')'"));
  EXPECT_THAT(plan_error("(a (b))\n"), HasSubstr("x.plan:1:4: unexpected '(' inside a step"));
  EXPECT_THAT(plan_error("(a b) c\n"), HasSubstr("x.plan:1:7: unexpected text after the step: 'c'"));
  EXPECT_THAT(plan_error("(a b))\n"), HasSubstr("x.plan:1:6: unexpected text after the step"));
  EXPECT_THAT(plan_error("\n  (  )\n"), HasSubstr("x.plan:2:3: empty step '()'"));
  EXPECT_THAT(plan_error("a b)\n"), HasSubstr("x.plan:1:1: expected a step"));
  EXPECT_THAT(plan_error("0: (a) [1\n"), HasSubstr("x.plan:1:8: missing ']'"));
  EXPECT_THAT(plan_error("(a)\n(b\0c)\n"s), HasSubstr("x.plan:2:3: NUL byte (0x00)"));
  EXPECT_THAT(plan_error("(a " + std::string(70000, 'x') + ")\n"),
              HasSubstr("x.plan:1: line of 70004 bytes is longer than the limit of 65536"));
  // VAL reads several steps on a line; comments may follow anything.
  EXPECT_EQ(parse_plan_text("(a x) (b y) ; two\n3: (C z) [1.000] ; three\n4 (d)\n;(not a step)\n"),
            (std::vector<std::string>{"(a x)", "(b y)", "(c z)", "(d)"}));
}

// 20 objects and one action over three of them, no preconditions: 8,000 operators.
Task ground_wide(std::size_t memory_mb) {
  std::string objects;
  for (int k = 0; k < 20; ++k) objects += " o" + std::to_string(k);
  Domain d = parse_domain(
      "(define (domain wide) (:predicates (p ?x ?y ?z)) (:action a :parameters (?x ?y ?z) :effect (p ?x ?y ?z)))", "d.pddl");
  Problem p = parse_problem("(define (problem w) (:domain wide) (:objects" + objects + ") (:goal (p o0 o1 o2)))", "p.pddl", d);
  return ground(d, p, GroundingLimits{memory_mb});
}

TEST(GroundingLimit, StopsAtTheBoundWithCountsSoFar) {
  try {
    ground_wide(1);
    FAIL() << "grounding 8,000 operators fit in 1 MB";
  } catch (const GroundingLimitError& e) {
    EXPECT_THAT(e.what(), HasSubstr("grounding needs more than 1 MB (facts "));
    EXPECT_THAT(e.what(), HasSubstr("so far); raise --memory-limit"));
    EXPECT_GT(e.operators(), 0u);
    EXPECT_LT(e.operators(), 8000u);
  }
  EXPECT_EQ(ground_wide(0).num_operators(), 8000u);  // the default bound is far above this
  EXPECT_GE(default_grounding_memory_mb(), 256u);
  EXPECT_LE(default_grounding_memory_mb(), 4096u);
}

}  // namespace
}  // namespace explica::planner
