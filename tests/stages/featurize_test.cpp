#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "formats/memory_stream.hpp"
#include "planner/heuristics/lm_cut.hpp"
#include "planner/search/exact_goal_distance.hpp"
#include "stages/featurize.hpp"
#include "stages/permute.hpp"
#include "stages/task_cache.hpp"
#include "tests/stages/rover_corpus.hpp"

namespace explica::stages {
namespace {

bool has(const formats::FeatureItem& item, const std::string& name) {
  return std::any_of(item.attributes.begin(), item.attributes.end(), [&](const auto& a) { return a.name == name; });
}

TEST(Featurize, OneItemPerActionStartingWithStart) {
  auto corpus = test::rover_corpus(3, 11);
  formats::VectorSource<formats::LabeledPlan> in(corpus);
  formats::VectorSink<formats::FeatureSequence> out;
  featurize(in, out, {FeatureTemplates::parse("paper"), LabelScheme::Pair});
  ASSERT_TRUE(out.closed);
  ASSERT_EQ(out.records.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& seq = out.records[k];
    const auto& plan = corpus[k];
    ASSERT_EQ(seq.items.size(), plan.plan.actions.size() + 1);
    EXPECT_EQ(seq.sequence_id, plan.plan.plan_id);
    EXPECT_EQ(seq.templates, "action,action_args,state");
    EXPECT_TRUE(has(seq.items[0], "a=START"));
    EXPECT_EQ(seq.items[0].label.rfind("START>", 0), 0u) << seq.items[0].label;
    for (std::size_t i = 1; i < seq.items.size(); ++i) {
      EXPECT_TRUE(has(seq.items[i], "aa=" + plan.plan.actions[i - 1]));
      EXPECT_EQ(seq.items[i].label, encode_step_label(plan.labels[i], LabelScheme::Pair));
    }
  }
}

TEST(Featurize, StateFeaturesFollowThePrefix) {
  auto corpus = test::rover_corpus(1, 5);
  const auto& plan = corpus[0];
  TaskCache cache;
  const auto task = cache.get(plan.plan.problem);
  const auto seq = featurize_plan(plan, *task, {FeatureTemplates::parse("paper"), LabelScheme::Pair});
  // After a navigate to X, the state holds (at X) and no longer the previous position.
  for (std::size_t i = 1; i < seq.items.size(); ++i) {
    const std::string& action = plan.plan.actions[i - 1];
    if (action.rfind("(navigate ", 0) != 0) continue;
    const auto from = action.substr(10, action.find(' ', 10) - 10);
    const auto to = action.substr(action.find(' ', 10) + 1, action.size() - action.find(' ', 10) - 2);
    EXPECT_TRUE(has(seq.items[i], "s=(at " + to + ")")) << action;
    EXPECT_FALSE(has(seq.items[i], "s=(at " + from + ")")) << action;
  }
}

TEST(Featurize, OursAddsLiftedAndGoalProgress) {
  auto corpus = test::rover_corpus(1, 7);
  TaskCache cache;
  const auto task = cache.get(corpus[0].plan.problem);
  const auto seq = featurize_plan(corpus[0], *task, {FeatureTemplates::parse("ours"), LabelScheme::Pair});
  EXPECT_EQ(FeatureTemplates::parse("ours").spec(), "action,action_args,state,added,deleted,lifted,goal_progress,optimal_progress,targets");
  int fell = 0;
  for (std::size_t i = 1; i < seq.items.size(); ++i) {
    fell += has(seq.items[i], "hff=fell");
    const bool one_of = has(seq.items[i], "hff=fell") || has(seq.items[i], "hff=same") || has(seq.items[i], "hff=rose");
    EXPECT_TRUE(one_of) << "item " << i;
  }
  EXPECT_GT(fell, 0);  // an FF plan for G' does bring G nearer somewhere
  EXPECT_TRUE(has(seq.items.back(), "hff=zero"));  // G' includes G: the plan ends with G reached
}

// The rover labeler's first rule (∅ unless the exact optimal cost to G falls) is what
// optimal_progress computes, from the task alone (a fall can still be ∅: a tie between tasks).
TEST(Featurize, OptimalProgressFollowsTheLabelersFirstRule) {
  auto corpus = test::rover_corpus(6, 13);
  TaskCache cache;
  for (const auto& plan : corpus) {
    const auto task = cache.get(plan.plan.problem);
    const auto seq = featurize_plan(plan, *task, {FeatureTemplates::parse("optimal_progress"), LabelScheme::Pair});
    for (std::size_t i = 1; i < seq.items.size(); ++i)
      if (!plan.labels[i].current.empty()) {
        EXPECT_TRUE(has(seq.items[i], "opt=fell"))
            << plan.plan.plan_id << " step " << i << " " << plan.plan.actions[i - 1];
      }
  }
}

// The featurize stage shares grounded tasks and exact distance tables between the permuted copies
// of a problem (stages/task_cache.hpp, DistanceTables): every sequence is the one featurizing that
// copy alone on a freshly grounded task gives, with the templates that use the tables.
TEST(Featurize, CopiesSharingTasksAndDistanceTablesGiveTheSequencesOfAFreshStart) {
  const auto corpus = test::rover_corpus(3, 23);
  formats::VectorSource<formats::LabeledPlan> source(corpus);
  formats::VectorSink<formats::LabeledPlan> permuted;
  permute(source, permuted, {.per_plan = 5, .seed = 3, .keep_original = true});
  ASSERT_EQ(permuted.records.size(), 18u);
  const FeaturizeParameters parameters{FeatureTemplates::parse("ours"), LabelScheme::Pair, 1};
  formats::VectorSource<formats::LabeledPlan> in(permuted.records);
  formats::VectorSink<formats::FeatureSequence> out;
  featurize(in, out, parameters);
  ASSERT_EQ(out.records.size(), permuted.records.size());
  for (std::size_t k = 0; k < permuted.records.size(); ++k) {
    const auto& p = permuted.records[k].plan.problem;
    const planner::Task fresh = planner::load_task(p.domain_pddl, "domain.pddl", p.problem_pddl, "p.pddl");
    const auto alone = featurize_plan(permuted.records[k], fresh, parameters);
    ASSERT_EQ(alone.items.size(), out.records[k].items.size());
    for (std::size_t i = 0; i < alone.items.size(); ++i) {
      ASSERT_EQ(alone.items[i].label, out.records[k].items[i].label);
      ASSERT_EQ(alone.items[i].attributes.size(), out.records[k].items[i].attributes.size()) << p.problem_id << " " << i;
      for (std::size_t a = 0; a < alone.items[i].attributes.size(); ++a) {
        EXPECT_EQ(alone.items[i].attributes[a].name, out.records[k].items[i].attributes[a].name);
        EXPECT_EQ(alone.items[i].attributes[a].value, out.records[k].items[i].attributes[a].value);
      }
    }
  }
}

TEST(ExactGoalDistance, MatchesAStarWithLmCutAndIgnoresIrrelevantFacts) {
  auto corpus = test::rover_corpus(3, 17);
  TaskCache cache;
  for (const auto& plan : corpus) {
    const auto task = cache.get(plan.plan.problem);
    PlanFeaturizer featurizer(*task, plan.plan.problem.public_goal, FeatureTemplates::parse("paper"));
    planner::ExactGoalDistance exact(*task, featurizer.public_goal());
    planner::LmCut lm_cut(*task);
    planner::State s = task->initial_state();
    // Every prefix state: the enumerated distance is never below LM-cut (admissible) and
    // decreases by at most one per unit-cost step.
    std::int64_t last = exact.distance(s);
    EXPECT_GE(last, lm_cut.value(s, &featurizer.public_goal()));
    for (const auto& a : plan.plan.actions) {
      s = task->successor(*task->find_operator(a), s);
      const std::int64_t d = exact.distance(s);
      EXPECT_GE(d, lm_cut.value(s, &featurizer.public_goal()));
      EXPECT_GE(d, last - 1) << a;
      last = d;
    }
    EXPECT_EQ(last, 0);  // the plan reaches G' and so G
    for (std::size_t f = 0; f < task->num_facts(); ++f)
      if (task->fact_name(static_cast<planner::FactId>(f)).rfind("(visited ", 0) == 0) {
        EXPECT_FALSE(exact.relevant_facts()[f]) << task->fact_name(static_cast<planner::FactId>(f));
      }
  }
}

// targets' guess is current>next by the task structure; on rover plans it should mostly agree
// with the ground truth's labels (the rest is what the CRF learns).
TEST(Featurize, TargetsGuessMostlyAgreesWithTheRoverLabels) {
  auto corpus = test::rover_corpus(6, 19);
  TaskCache cache;
  const std::map<std::string, std::string> task_of{
      {"load", "COLLECT"}, {"unload", "STORE"}, {"observe", "OBSERVE"}, {"none", ""}, {"tie", ""}};  // the labeler says ∅ on ties
  int agree = 0, total = 0;
  for (const auto& plan : corpus) {
    const auto task = cache.get(plan.plan.problem);
    const auto seq = featurize_plan(plan, *task, {FeatureTemplates::parse("targets"), LabelScheme::Pair});
    for (std::size_t i = 1; i < seq.items.size(); ++i) {
      std::string guess;
      for (const auto& a : seq.items[i].attributes)
        if (a.name.rfind("guess=", 0) == 0) guess = a.name.substr(6);
      ASSERT_FALSE(guess.empty()) << "item " << i;
      const auto cut = guess.find('>');
      const auto cur = task_of.at(guess.substr(0, cut)), nxt = task_of.at(guess.substr(cut + 1));
      const auto& label = plan.labels[i];
      const std::string want_cur = label.current.empty() ? "" : label.current.front();
      const std::string want_next = label.next.empty() ? "" : label.next.front();
      agree += (cur == want_cur && nxt == want_next);
      ++total;
    }
  }
  EXPECT_GE(agree, total * 9 / 10) << agree << " of " << total;
}

TEST(Featurize, MismatchedLabelsAndBadActionsAreErrors) {
  auto corpus = test::rover_corpus(1, 3);
  TaskCache cache;
  const auto task = cache.get(corpus[0].plan.problem);
  auto short_labels = corpus[0];
  short_labels.labels.pop_back();
  EXPECT_THROW(featurize_plan(short_labels, *task, {}), std::runtime_error);
  auto bad = corpus[0];
  bad.plan.actions.insert(bad.plan.actions.begin(), bad.plan.actions.back());
  bad.labels.push_back({});
  try {
    featurize_plan(bad, *task, {});
    FAIL() << "an inapplicable first step was featurized";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("step 1"), std::string::npos) << e.what();
  }
}

TEST(FeatureTemplates, UnknownNameIsRefused) {
  EXPECT_THROW(FeatureTemplates::parse("action,colour"), std::invalid_argument);
  EXPECT_EQ(FeatureTemplates::parse("state,action").spec(), "action,state");
}

}  // namespace
}  // namespace explica::stages
