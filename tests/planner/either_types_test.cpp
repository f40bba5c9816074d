// PDDL typing as IPC domains write it (issue 24 item 5): `either` types of parameters, predicate
// arguments, objects and constants, and types with two parents, on the small delivery domain of
// tests/planner/data/either: what the parser keeps, how many operators grounding makes (each
// count is worked out by hand beside it), and that planning and validation work on it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "planner/planner.hpp"
#include "planner/plan_file.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"

namespace explica::planner {
namespace {

using ::testing::HasSubstr;

std::string data(const std::string& file) { return std::string(EXPLICA_SOURCE_DIR) + "/tests/planner/data/either/" + file; }

Task load_delivery() { return load_task_files(data("domain.pddl"), data("p01.pddl")); }

std::size_t operators_of(const Task& t, const std::string& action) {
  return static_cast<std::size_t>(std::count_if(t.operators().begin(), t.operators().end(), [&](const Operator& o) {
    return o.name.rfind("(" + action + " ", 0) == 0;
  }));
}

std::string domain_error(const std::string& text) {
  try {
    parse_domain(text, "d.pddl");
  } catch (const PddlError& e) {
    return e.what();
  }
  return "no error";
}

TEST(EitherTypes, ParserKeepsBothParentsAndCanonicalUnions) {
  const Task t = load_delivery();
  const Domain& d = t.domain();
  EXPECT_EQ(d.type_parents.at("hub"), (std::vector<std::string>{"airport", "depot"}));   // - (either depot airport)
  EXPECT_EQ(d.type_parents.at("port"), (std::vector<std::string>{"airport", "depot"}));  // listed twice
  EXPECT_EQ(d.type_parents.at("truck"), (std::vector<std::string>{"vehicle"}));
  ASSERT_NE(d.find_predicate("at"), nullptr);
  EXPECT_EQ(d.find_predicate("at")->parameter_types, (std::vector<std::string>{"(either item vehicle)", "place"}));
  ASSERT_EQ(d.constants.size(), 1u);
  EXPECT_EQ(d.constants[0].type, "(either airport depot)");
  EXPECT_TRUE(d.is_subtype("hub", "place"));
  EXPECT_TRUE(d.is_subtype("port", "airport"));
  EXPECT_TRUE(d.is_subtype("(either truck plane)", "truck"));  // an object of an either type is each member
  EXPECT_TRUE(d.is_subtype("truck", "(either truck plane)"));  // a parameter of one ranges over the union
  EXPECT_FALSE(d.is_subtype("depot", "airport"));
  EXPECT_FALSE(d.is_subtype("parcel", "(either truck plane)"));
  EXPECT_EQ(either_type({"b", "a", "b"}), "(either a b)");
  EXPECT_EQ(either_type({"a"}), "a");
  EXPECT_EQ(either_type({"a", "object"}), "object");
  EXPECT_EQ(type_members("(either a b)"), (std::vector<std::string>{"a", "b"}));
}

TEST(EitherTypes, GroundingRangesOverUnionsAndBothParents) {
  const Task t = load_delivery();
  // Objects: t1 truck, pl1 plane, c1 (either truck plane), d1 d2 depot, a1 a2 airport, h1 hub,
  // pt1 port, pk1 parcel, l1 letter; constant base (either depot airport).
  //   trucks {t1 c1}, planes {pl1 c1}, truck ∪ plane {t1 pl1 c1}
  //   airports {a1 a2 h1 pt1 base}, depot ∪ airport {d1 d2 a1 a2 h1 pt1 base}
  EXPECT_EQ(operators_of(t, "park"), 2u);
  EXPECT_EQ(operators_of(t, "hangar"), 2u);
  EXPECT_EQ(operators_of(t, "refuel"), 5u);
  EXPECT_EQ(operators_of(t, "inspect"), 3u * 7u);
  EXPECT_TRUE(t.find_operator("(park c1)").has_value());
  EXPECT_TRUE(t.find_operator("(hangar c1)").has_value());
  EXPECT_FALSE(t.find_operator("(park pl1)").has_value());
  EXPECT_TRUE(t.find_operator("(refuel h1)").has_value());
  EXPECT_TRUE(t.find_operator("(refuel pt1)").has_value());
  EXPECT_TRUE(t.find_operator("(refuel base)").has_value());
  EXPECT_FALSE(t.find_operator("(refuel d1)").has_value());
  // c1 reaches pt1 by road (a depot), then flies from it (an airport): both of its types at work.
  EXPECT_TRUE(t.find_operator("(drive c1 d2 pt1)").has_value());
  EXPECT_TRUE(t.find_operator("(fly c1 pt1 a2)").has_value());
}

TEST(EitherTypes, PlansAndValidatesOnTheDomain) {
  const Task t = load_delivery();
  const PlanValidation hand = validate_plan(t, read_plan_file(data("p01.plan")));
  EXPECT_TRUE(hand.valid) << hand.reason;
  EXPECT_EQ(hand.cost, 7);
  for (const char* search : {"ff", "gbfs", "astar"}) {
    PlannerConfig config;
    config.search = search;
    const SearchResult r = solve_task(t, config);
    ASSERT_EQ(r.status, SearchStatus::solved) << search;
    EXPECT_TRUE(validate_plan(t, operator_names(t, r.plan)).valid) << search;
    if (std::string(search) == "astar") {
      EXPECT_EQ(r.cost, 7) << "the hand plan is optimal";
    }
  }
  const PlanValidation bad = validate_plan(t, {"(park pl1)"});
  EXPECT_FALSE(bad.valid);
  EXPECT_EQ(bad.failed_precondition, "object 'pl1' of type plane is not a truck (parameter ?t)");
}

TEST(EitherTypes, MalformedEitherAndCyclesThroughASecondParentAreErrors) {
  EXPECT_THAT(domain_error("(define (domain d) (:types a - (either)))"), HasSubstr("(either) names no type"));
  EXPECT_THAT(domain_error("(define (domain d) (:types a - (union b c)))"),
              HasSubstr("expected a type name or (either TYPE...) after '-'"));
  EXPECT_THAT(domain_error("(define (domain d) (:types b c) (:predicates (p ?x - (either b (c)))))"),
              HasSubstr("expected a type name in (either ...), found a list"));
  EXPECT_THAT(domain_error("(define (domain d) (:types b c) (:predicates (p ?x - (either b zz))))"),
              HasSubstr("undefined type 'zz'"));
  EXPECT_THAT(domain_error("(define (domain d) (:types a - (either b c)\n c - a))"), HasSubstr("is its own ancestor"));
  EXPECT_THAT(domain_error("(define (domain d) (:types a - b\n a - c\n c - a))"), HasSubstr("is its own ancestor"));
  const Domain d = parse_domain("(define (domain d) (:types a - b\n a - b))", "d.pddl");
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("d.pddl:2:2: warning: type 'a' declared again, identically"));
}

}  // namespace
}  // namespace explica::planner
