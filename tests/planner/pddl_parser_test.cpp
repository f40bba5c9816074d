// The PDDL front end: what loads, and what each broken file is told.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/pddl/model.hpp"
#include "planner/task.hpp"

namespace explica::planner {
namespace {

using ::testing::HasSubstr;

const char* kDomain = R"(; a comment
(define (domain Move)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room - object)
  (:constants hall - room)
  (:predicates (AT ?r - room) (door ?a ?b - room))
  (:action GO
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (door ?a ?b) (not (= ?a ?b)))
    :effect (and (not (at ?a)) (at ?b))))
)";

std::string error_of(const std::string& domain, const std::string& problem = "") {
  try {
    Domain d = parse_domain(domain, "d.pddl");
    if (!problem.empty()) parse_problem(problem, "p.pddl", d);
  } catch (const PddlError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PddlParser, ReadsCaseInsensitiveNamesConstantsAndComments) {
  Domain d = parse_domain(kDomain, "d.pddl");
  EXPECT_EQ(d.name, "move");
  ASSERT_EQ(d.actions.size(), 1u);
  EXPECT_EQ(d.actions[0].name, "go");
  EXPECT_EQ(d.actions[0].precondition.size(), 3u);
  Problem p = parse_problem("(define (problem P1) (:domain MOVE) (:objects Kitchen - ROOM)"
                            "(:init (At HALL) (door hall kitchen)) (:goal (at KITCHEN)))",
                            "p.pddl", d);
  Task t = ground(d, p);
  EXPECT_TRUE(t.find_operator("(GO Hall   Kitchen)").has_value());
  EXPECT_FALSE(t.find_operator("(go hall hall)").has_value());  // (= ?a ?b) excluded it
  EXPECT_EQ(t.static_facts(), std::vector<std::string>{"(door hall kitchen)"});
}

TEST(PddlParser, AVariableRightAfterANameStartsANewToken) {
  // IPC 2002 Zenotravel writes "(aircraft?a)"; FF 2.3 and Fast Downward read (aircraft ?a).
  std::string domain = kDomain;
  domain.replace(domain.find("(door ?a ?b) (not"), std::string("(door ?a ?b)").size(), "(door?a ?b)");
  Domain d = parse_domain(domain, "d.pddl");
  ASSERT_EQ(d.actions.size(), 1u);
  EXPECT_EQ(d.actions[0].precondition.size(), 3u);
}

TEST(PddlParser, UndeclaredTypesWithoutTypesSectionLoadAsObjectWithWarning) {
  const char* domain = "(define (domain d) (:predicates (at ?x)) (:action a :parameters (?x - loc) :precondition (at ?x) :effect (not (at ?x))))";
  Domain d = parse_domain(domain, "d.pddl");
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("d.pddl:1:"));
  EXPECT_THAT(d.warnings[0], HasSubstr("'loc'"));
  Problem p = parse_problem("(define (problem p) (:domain d) (:objects l1 l2 - loc) (:init (at l1)) (:goal (not (at l1))))", "p.pddl", d);
  EXPECT_EQ(p.warnings.size(), 1u);
  Task t = ground(d, p);
  EXPECT_TRUE(t.find_operator("(a l1)").has_value());
}

struct BrokenCase {
  friend void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.name; }
  std::string name, domain, problem, expected_location, expected_text;
};

class BrokenFiles : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenFiles, ErrorNamesLocationAndWhat) {
  const auto& c = GetParam();
  std::string what = error_of(c.domain, c.problem);
  EXPECT_THAT(what, HasSubstr(c.expected_location)) << what;
  EXPECT_THAT(what, HasSubstr(c.expected_text)) << what;
}

const std::string kSmall = "(define (domain d) (:requirements :typing) (:types t) (:predicates (p ?x - t))\n"
                           "(:action a :parameters (?x - t) :precondition (p ?x) :effect (not (p ?x))))";

INSTANTIATE_TEST_SUITE_P(
    Pddl, BrokenFiles,
    ::testing::Values(
        BrokenCase{"unbalanced", "(define (domain d)\n  (:predicates (p)", "", "d.pddl:2:3", "unbalanced '('"},
        BrokenCase{"undefined_predicate", "(define (domain d) (:predicates (p))\n (:action a :parameters () :precondition (q) :effect (p)))", "",
                   "d.pddl:2:42", "undefined predicate 'q'"},
        BrokenCase{"arity", "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p ?x ?x) :effect (p ?x)))", "",
                   "d.pddl:2:44", "arity 1, used with 2 arguments"},
        BrokenCase{"undefined_variable", "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p ?y) :effect (p ?x)))", "",
                   "d.pddl:2:47", "undefined variable '?y'"},
        BrokenCase{"undefined_type", "(define (domain d) (:types t) (:predicates (p ?x - u)))", "", "d.pddl:1:52",
                   "undefined type 'u'"},
        BrokenCase{"forall", "(define (domain d) (:predicates (p ?x))\n (:action a :parameters () :precondition (forall (?x) (p ?x)) :effect (p ?x)))", "",
                   "d.pddl:2:42", "'forall' is not supported"},
        BrokenCase{"when", "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p ?x) :effect (when (p ?x) (not (p ?x)))))", "",
                   "d.pddl:2:59", "'when' is not supported"},
        BrokenCase{"numeric_fluent", "(define (domain d) (:predicates (p)) (:functions (fuel))\n (:action a :parameters () :precondition (p) :effect (increase (fuel) 1)))", "",
                   "d.pddl:2:64", "increase of a numeric fluent other than (total-cost)"},
        BrokenCase{"undefined_object", kSmall, "(define (problem p) (:domain d) (:objects o - t)\n (:init (p z)) (:goal (p o)))",
                   "p.pddl:2:12", "undefined object 'z'"},
        BrokenCase{"problem_undefined_type", kSmall, "(define (problem p) (:domain d)\n (:objects o - w) (:init) (:goal (p o)))",
                   "p.pddl:2:16", "undefined type 'w'"},
        BrokenCase{"problem_arity", kSmall, "(define (problem p) (:domain d) (:objects o - t) (:init)\n (:goal (p o o)))",
                   "p.pddl:2:9", "arity 1, used with 2 arguments"},
        BrokenCase{"no_goal", kSmall, "(define (problem p) (:domain d) (:objects o - t) (:init (p o)))", "p.pddl:1:1",
                   "has no (:goal"}),
    [](const auto& case_info) { return case_info.param.name; });

}  // namespace
}  // namespace explica::planner
