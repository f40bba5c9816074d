#include <gtest/gtest.h>

#include <set>

#include "formats/binary_codec.hpp"
#include "formats/memory_stream.hpp"
#include "planner/validator.hpp"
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
