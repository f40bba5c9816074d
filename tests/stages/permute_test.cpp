#include <gtest/gtest.h>

#include <set>

#include "formats/binary_codec.hpp"
#include "formats/memory_stream.hpp"
#include "planner/validator.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_solver.hpp"
#include "stages/permute.hpp"
#include "stages/task_cache.hpp"
#include "tests/stages/rover_corpus.hpp"

namespace explica::stages {
namespace {

std::vector<formats::LabeledPlan> run_permute(const std::vector<formats::LabeledPlan>& corpus, PermuteParameters p) {
  formats::VectorSource<formats::LabeledPlan> in(corpus);
  formats::VectorSink<formats::LabeledPlan> out;
  permute(in, out, p);
  EXPECT_TRUE(out.closed);
  return out.records;
}

TEST(Permute, CopiesAreValidDistinctAndKeepLabelsAndGroup) {
  const auto corpus = test::rover_corpus(2, 21);
  const auto out = run_permute(corpus, {.per_plan = 6, .seed = 9, .keep_original = true});
  ASSERT_EQ(out.size(), 2u * 7u);
  TaskCache cache;
  std::set<std::string> problems, ids;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const auto& copy = out[k];
    const auto& source = corpus[k / 7];
    EXPECT_EQ(copy.labels.size(), source.labels.size());
    for (std::size_t i = 0; i < copy.labels.size(); ++i) {
      EXPECT_EQ(copy.labels[i].current, source.labels[i].current);
      EXPECT_EQ(copy.labels[i].next, source.labels[i].next);
    }
    const std::string expected_group = source.plan.problem.group_id.empty() ? source.plan.problem.problem_id
                                                                            : source.plan.problem.group_id;
    if (k % 7) {
      EXPECT_EQ(copy.plan.problem.group_id, expected_group);
    }
    const auto task = cache.get(copy.plan.problem);
    const auto validation = planner::validate_plan(*task, copy.plan.actions);
    EXPECT_TRUE(validation.valid) << copy.plan.plan_id << ": " << validation.reason;
    problems.insert(copy.plan.problem.problem_pddl);
    ids.insert(copy.plan.plan_id);
  }
  EXPECT_EQ(problems.size(), out.size()) << "a permutation repeated (or equals its source)";
  EXPECT_EQ(ids.size(), out.size());
}

// Featurize, label and score ground each source problem once: its permuted copies get the
// grounded task renamed (planner::rename_objects), which must be the task grounding the copy gives.
TEST(Permute, TaskCacheGroundsEachSourceOnceAndRenamesItForItsCopies) {
  const auto corpus = test::rover_corpus(3, 31);
  const auto out = run_permute(corpus, {.per_plan = 8, .seed = 4, .keep_original = true});
  ASSERT_EQ(out.size(), 3u * 9u);
  TaskCache cache;
  for (const auto& copy : out) {
    const auto& p = copy.plan.problem;
    const auto cached = cache.get(p);
    const planner::Task fresh = planner::load_task(p.domain_pddl, p.domain_name + "/domain.pddl", p.problem_pddl, p.problem_id + ".pddl");
    ASSERT_EQ(cached->num_facts(), fresh.num_facts()) << p.problem_id;
    for (planner::FactId f = 0; f < static_cast<planner::FactId>(fresh.num_facts()); ++f)
      ASSERT_EQ(cached->fact_name(f), fresh.fact_name(f));
    EXPECT_EQ(cached->static_facts(), fresh.static_facts());
    ASSERT_EQ(cached->num_operators(), fresh.num_operators());
    for (planner::OperatorId o = 0; o < static_cast<planner::OperatorId>(fresh.num_operators()); ++o) {
      ASSERT_EQ(cached->op(o).name, fresh.op(o).name);
      ASSERT_EQ(cached->op(o).pre, fresh.op(o).pre);
      ASSERT_EQ(cached->op(o).add, fresh.op(o).add);
      ASSERT_EQ(cached->op(o).del, fresh.op(o).del);
    }
    EXPECT_EQ(cached->initial_state().facts(), fresh.initial_state().facts());
    EXPECT_EQ(cached->goal().facts, fresh.goal().facts);
    EXPECT_TRUE(planner::validate_plan(*cached, copy.plan.actions).valid) << copy.plan.plan_id;
  }
  // The originals are written as they came, the copies by the problem writer: the same shape.
  EXPECT_EQ(cache.grounded(), 3u);
  EXPECT_EQ(cache.renamed(), 3u * 8u);
}

// Heavy blocks name the table's level in the domain (constant h1): a copy that exchanged h1 with
// another level would put blocks on the table at some height.  Every copy keeps h1 the table's
// level: each (level-of B h1) of its :init is a block B on the table.
TEST(Permute, NeverRenamesTheDomainsConstants) {
  blocks::BlocksGeneratorParameters parameters;
  parameters.min_height = 4;
  parameters.max_height = 4;
  const blocks::BlocksProblemGenerator generator(parameters, 3);
  formats::LabeledPlan source;
  source.plan.problem = generator.problem(0);
  const auto layout = generator.layout(0);
  source.plan.actions = blocks::cost_optimal_plan(layout)->actions;
  const auto out = run_permute({source}, {.per_plan = 40, .seed = 2, .keep_original = false});
  ASSERT_EQ(out.size(), 40u);
  TaskCache cache;
  for (const auto& copy : out) {
    const auto task = cache.get(copy.plan.problem);
    const auto domain = planner::parse_domain(copy.plan.problem.domain_pddl, "domain.pddl");
    const auto problem = planner::parse_problem(copy.plan.problem.problem_pddl, "copy.pddl", domain);
    int on_table_level = 0;
    for (const auto& atom : problem.init) {
      if (atom.predicate != "level-of" || atom.args[1] != "h1") continue;
      ++on_table_level;
      bool on_table = false;
      for (const auto& other : problem.init) on_table |= other.predicate == "ontable" && other.args[0] == atom.args[0];
      EXPECT_TRUE(on_table) << copy.plan.problem.problem_id << ": (level-of " << atom.args[0] << " h1) off the table";
    }
    EXPECT_EQ(on_table_level, static_cast<int>(layout.stacks.size())) << copy.plan.problem.problem_id;
    EXPECT_TRUE(planner::validate_plan(*task, copy.plan.actions).valid) << copy.plan.plan_id;
  }
  EXPECT_EQ(cache.grounded(), 1u) << "every copy is a renaming of the source";
}

TEST(Permute, SameSeedSameCopiesOtherSeedOtherCopies) {
  const auto corpus = test::rover_corpus(1, 4);
  const auto a = run_permute(corpus, {.per_plan = 3, .seed = 5, .keep_original = false});
  const auto b = run_permute(corpus, {.per_plan = 3, .seed = 5, .keep_original = false});
  const auto c = run_permute(corpus, {.per_plan = 3, .seed = 6, .keep_original = false});
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(formats::encode_record(a[k]), formats::encode_record(b[k]));
  EXPECT_NE(formats::encode_record(a[0]), formats::encode_record(c[0]));
}

TEST(Permute, NeverMoreCopiesThanDistinctPermutations) {
  // A problem with two objects of one type has exactly one non-identity permutation.
  formats::LabeledPlan lp;
  lp.plan.plan_id = "tiny/ff";
  lp.plan.problem.problem_id = "tiny";
  lp.plan.problem.domain_name = "swap";
  lp.plan.problem.domain_pddl =
      "(define (domain swap) (:requirements :strips :typing) (:types box) (:predicates (at ?b - box))"
      " (:action touch :parameters (?b - box) :precondition (at ?b) :effect (not (at ?b))))";
  lp.plan.problem.problem_pddl =
      "(define (problem tiny) (:domain swap) (:objects a b - box) (:init (at a)) (:goal (and (not (at a)))))";
  lp.plan.actions = {"(touch a)"};
  lp.labels = {{{"START"}, {}}, {{"T"}, {}}};
  const auto out = run_permute({lp}, {.per_plan = 50, .seed = 1, .keep_original = false});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].plan.actions[0], "(touch b)");
  EXPECT_NE(out[0].plan.problem.problem_pddl.find("(at b)"), std::string::npos);
}

}  // namespace
}  // namespace explica::stages
