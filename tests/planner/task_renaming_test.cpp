// rename_objects (planner/task.hpp): the grounded task of a problem with its objects renamed is,
// field for field, the task grounding that problem gives — on IPC tasks of five domains (typed,
// untyped, action costs with function values, negative preconditions), under random renamings —
// and a problem that is not a renaming (an atom changed, a type changed, a constant renamed) is
// refused rather than given a wrong task.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "formats/text_file.hpp"
#include "planner/pddl/problem_writer.hpp"
#include "planner_test_support.hpp"

namespace explica::planner {
namespace {

using testing::ipc;
using Renaming = std::map<std::string, std::string>;

// Object names exchanged at random within each type; the domain's constants keep theirs.
Renaming random_renaming(const Domain& d, const Problem& p, std::uint64_t seed) {
  std::map<std::string, std::vector<std::string>> by_type;
  for (const auto& o : p.objects) {
    bool constant = false;
    for (const auto& c : d.constants) constant |= c.name == o.name;
    if (!constant) by_type[o.type].push_back(o.name);
  }
  std::mt19937_64 rng(seed);
  Renaming rename;
  for (auto& [type, names] : by_type) {
    std::vector<std::string> shuffled = names;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] != shuffled[k]) rename.emplace(names[k], shuffled[k]);
  }
  return rename;
}

void expect_same_task(const Task& expected, const Task& actual) {
  ASSERT_EQ(expected.num_facts(), actual.num_facts());
  for (FactId f = 0; f < static_cast<FactId>(expected.num_facts()); ++f) {
    ASSERT_EQ(expected.fact_name(f), actual.fact_name(f)) << "fact " << f;
    ASSERT_EQ(actual.find_fact(expected.fact_name(f)), std::optional<FactId>(f));
  }
  EXPECT_EQ(expected.static_facts(), actual.static_facts());
  for (const auto& s : expected.static_facts()) EXPECT_TRUE(actual.is_static_fact(s)) << s;
  ASSERT_EQ(expected.num_operators(), actual.num_operators());
  for (OperatorId o = 0; o < static_cast<OperatorId>(expected.num_operators()); ++o) {
    const Operator& e = expected.op(o);
    const Operator& a = actual.op(o);
    ASSERT_EQ(e.name, a.name) << "operator " << o;
    EXPECT_EQ(e.pre, a.pre);
    EXPECT_EQ(e.pre_neg, a.pre_neg);
    EXPECT_EQ(e.add, a.add);
    EXPECT_EQ(e.del, a.del);
    EXPECT_EQ(e.cost, a.cost);
    ASSERT_EQ(actual.find_operator(e.name), std::optional<OperatorId>(o));
  }
  EXPECT_EQ(expected.initial_state().facts(), actual.initial_state().facts());
  EXPECT_EQ(expected.goal().facts, actual.goal().facts);
  EXPECT_EQ(expected.goal().negated, actual.goal().negated);
  EXPECT_EQ(expected.goal().impossible, actual.goal().impossible);
  EXPECT_EQ(expected.goal().impossible_atoms, actual.goal().impossible_atoms);
  EXPECT_EQ(expected.unit_cost(), actual.unit_cost());
  EXPECT_EQ(expected.problem_name(), actual.problem_name());
  EXPECT_EQ(expected.domain_name(), actual.domain_name());
  EXPECT_EQ(expected.warnings(), actual.warnings());
}

struct Loaded {
  Domain domain;
  Problem problem;
};

Loaded load(const std::string& domain_text, const std::string& problem_text) {
  Loaded l{parse_domain(domain_text, "domain.pddl"), {}};
  l.problem = parse_problem(problem_text, "problem.pddl", l.domain);
  return l;
}

Loaded load_ipc_files(const std::string& dir, const std::string& problem) {
  return load(formats::read_text_file(ipc(dir + "/domain.pddl"), "domain"),
              formats::read_text_file(ipc(dir + "/" + problem), "problem"));
}

TEST(TaskRenaming, EqualsGroundingTheRenamedProblemOnIpcTasks) {
  const std::vector<std::pair<std::string, std::string>> tasks = {
      {"blocks", "probBLOCKS-6-0.pddl"}, {"rovers", "p03.pddl"}, {"gripper", "prob03.pddl"},
      {"elevators-opt08-strips", "p01.pddl"}, {"tiny-negprec", "p01.pddl"}};
  for (const auto& [dir, file] : tasks) {
    SCOPED_TRACE(dir + "/" + file);
    const Loaded original = load_ipc_files(dir, file);
    const Task base = ground(original.domain, original.problem);
    int renamings = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const Renaming rename = random_renaming(original.domain, original.problem, seed);
      if (rename.empty()) continue;  // the identity (3 rooms: 1 in 6)
      ++renamings;
      // The renamed problem as the permute stage writes it, parsed back.
      auto renamed = std::make_shared<const Problem>(
          parse_problem(write_problem(original.problem, rename), "renamed.pddl", original.domain));
      const Task expected = ground(original.domain, *renamed);
      const std::optional<Task> actual = rename_objects(base, renamed);
      ASSERT_TRUE(actual.has_value()) << "seed " << seed;
      expect_same_task(expected, *actual);
    }
    EXPECT_GE(renamings, 3);
  }
}

TEST(TaskRenaming, TheIdentityAndARenamingOfARenamingAreTheSameTask) {
  const Loaded original = load_ipc_files("rovers", "p03.pddl");
  const Task base = ground(original.domain, original.problem);
  auto same = std::make_shared<const Problem>(original.problem);
  expect_same_task(base, *rename_objects(base, same));
  const Renaming first = random_renaming(original.domain, original.problem, 7);
  auto once = std::make_shared<const Problem>(
      parse_problem(write_problem(original.problem, first), "once.pddl", original.domain));
  const Task renamed_once = *rename_objects(base, once);
  const Renaming second = random_renaming(original.domain, *once, 8);
  auto twice = std::make_shared<const Problem>(parse_problem(write_problem(*once, second), "twice.pddl", original.domain));
  expect_same_task(ground(original.domain, *twice), *rename_objects(renamed_once, twice));
}

const char* kDomainWithConstant = R"(
(define (domain lamp)
  (:requirements :strips :typing)
  (:types room)
  (:constants hall - room)
  (:predicates (at ?r - room) (door ?a ?b - room) (lit ?r - room))
  (:action move :parameters (?a ?b - room) :precondition (and (at ?a) (door ?a ?b))
     :effect (and (not (at ?a)) (at ?b)))
  (:action light-hall :parameters (?a - room) :precondition (and (at ?a) (door ?a hall)) :effect (lit hall)))
)";
const char* kProblemWithConstant = R"(
(define (problem lamp-1) (:domain lamp)
  (:objects kitchen study - room)
  (:init (at kitchen) (door kitchen hall) (door hall study) (door study hall))
  (:goal (and (lit hall) (at study))))
)";

TEST(TaskRenaming, RefusesAProblemThatIsNotARenaming) {
  const Loaded original = load(kDomainWithConstant, kProblemWithConstant);
  const Task base = ground(original.domain, original.problem);
  auto variant = [&](const std::string& text) {
    return std::make_shared<const Problem>(parse_problem(text, "variant.pddl", original.domain));
  };
  // Objects exchanged everywhere: a renaming, and the task grounding gives.
  auto swapped = variant(write_problem(original.problem, {{"kitchen", "study"}, {"study", "kitchen"}}));
  ASSERT_TRUE(rename_objects(base, swapped).has_value());
  expect_same_task(ground(original.domain, *swapped), *rename_objects(base, swapped));
  // The same objects, but one door leads elsewhere: not a renaming.
  EXPECT_FALSE(rename_objects(base, variant(R"((define (problem lamp-1) (:domain lamp)
      (:objects kitchen study - room)
      (:init (at kitchen) (door kitchen hall) (door hall study) (door kitchen study))
      (:goal (and (lit hall) (at study)))))"))
                   .has_value());
  // Another goal.
  EXPECT_FALSE(rename_objects(base, variant(R"((define (problem lamp-1) (:domain lamp)
      (:objects kitchen study - room)
      (:init (at kitchen) (door kitchen hall) (door hall study) (door study hall))
      (:goal (and (lit hall) (at kitchen)))))"))
                   .has_value());
  // The constant exchanged with an object: the actions' meaning changes, so no.
  auto constant_swapped = variant(write_problem(original.problem, {{"hall", "study"}, {"study", "hall"}}));
  EXPECT_FALSE(rename_objects(base, constant_swapped).has_value());
  // One object more.
  EXPECT_FALSE(rename_objects(base, variant(R"((define (problem lamp-1) (:domain lamp)
      (:objects kitchen study attic - room)
      (:init (at kitchen) (door kitchen hall) (door hall study) (door study hall))
      (:goal (and (lit hall) (at study)))))"))
                   .has_value());
}

}  // namespace
}  // namespace explica::planner
