#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <memory>

#include "formats/memory_stream.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "stages/explicability_evaluator.hpp"
#include "stages/featurize.hpp"
#include "stages/score.hpp"
#include "stages/synthesize.hpp"
#include "stages/train.hpp"
#include "tests/stages/rover_corpus.hpp"

namespace explica::stages {
namespace {

bool sanitize_build() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

crf::Model train_tiny_model(const FeatureTemplates& templates) {
  const auto corpus = test::rover_corpus(sanitize_build() ? 12 : 30, 101);
  std::vector<formats::FeatureSequence> sequences;
  for (const auto& lp : corpus) {
    const planner::Task task = planner::load_task(lp.plan.problem.domain_pddl, "domain.pddl",
                                                  lp.plan.problem.problem_pddl, "problem.pddl");
    sequences.push_back(featurize_plan(lp, task, {templates, LabelScheme::Pair}));
  }
  formats::VectorSource<formats::FeatureSequence> in(std::move(sequences));
  crf::TrainerOptions options;
  options.max_iterations = 40;
  return train(in, options).model;
}

// A small CRF trained on rover plans labeled by the ground truth (hidden goals 1-3), shared by
// every test of this file.
const crf::Model& tiny_model() {
  static const crf::Model model = train_tiny_model(FeatureTemplates::parse("paper"));
  return model;
}

// Templates whose step features depend on the step's `before` state and on the previous step.
const char* kPathTemplates = "action,action_args,state,added,deleted,lifted,goal_progress";
const crf::Model& tiny_path_model() {
  static const crf::Model model = train_tiny_model(FeatureTemplates::parse(kPathTemplates));
  return model;
}

std::vector<formats::Problem> problems(int count, std::uint64_t seed, int max_hidden = 6) {
  rover::RoverGeneratorParameters parameters;
  parameters.max_hidden = max_hidden;
  rover::RoverProblemGenerator generator(parameters, seed);
  std::vector<formats::Problem> out;
  for (int i = 0; i < count; ++i) out.push_back(generator.problem(static_cast<std::uint64_t>(i)));
  return out;
}

planner::Task task_of(const formats::Problem& p) {
  return planner::load_task(p.domain_pddl, "domain.pddl", p.problem_pddl, "problem.pddl");
}

SynthesizeParameters parameters(ExplicabilityMode mode, double alpha) {
  SynthesizeParameters s;
  s.objective = {mode, alpha};
  s.threads = 1;
  return s;
}

TEST(Synthesize, AlphaZeroReturnsExactlyFfsPlan) {
  for (const auto& problem : problems(sanitize_build() ? 3 : 8, 7)) {
    const planner::Task task = task_of(problem);
    planner::PlannerConfig ff;
    ff.search = "ff";
    const planner::SearchResult expected = planner::solve_task(task, ff);
    ASSERT_EQ(expected.status, planner::SearchStatus::solved);
    for (auto mode : {ExplicabilityMode::theta, ExplicabilityMode::beta, ExplicabilityMode::both}) {
      const formats::Plan plan = synthesize_plan(problem, tiny_model(), parameters(mode, 0.0));
      EXPECT_EQ(plan.status, "solved");
      EXPECT_EQ(plan.actions, planner::operator_names(task, expected.plan)) << problem.problem_id;
      EXPECT_EQ(plan.statistics.evaluations, expected.counters.evaluations);
    }
  }
}

TEST(Synthesize, PlansReachTheRobotsFullGoalIncludingHiddenGoals) {
  for (const auto& problem : problems(sanitize_build() ? 3 : 8, 23)) {
    ASSERT_FALSE(problem.hidden_goal.empty());
    const planner::Task task = task_of(problem);
    for (auto mode : {ExplicabilityMode::theta, ExplicabilityMode::beta, ExplicabilityMode::both}) {
      const formats::Plan plan = synthesize_plan(problem, tiny_model(), parameters(mode, 2.0));
      ASSERT_EQ(plan.status, "solved") << problem.problem_id;
      const planner::PlanValidation v = planner::validate_plan(task, plan.actions);
      EXPECT_TRUE(v.valid) << problem.problem_id << ": " << v.reason;
      EXPECT_EQ(plan.planner, std::string("ff-expd-") + to_string(mode) + "-a2");
      EXPECT_EQ(plan.plan_id, problem.problem_id + "/" + plan.planner);
      // Not merely the public goal: the hidden cells are visited too.
      const planner::Task public_task = task.with_goal(task.make_goal(problem.public_goal));
      EXPECT_TRUE(planner::validate_plan(public_task, plan.actions).valid);
    }
  }
}

// Forwards to an evaluator and records every value and prediction it returns.
class RecordingEvaluator final : public planner::Evaluator {
 public:
  explicit RecordingEvaluator(ExplicabilityEvaluator& inner) : inner_(inner) {}
  void evaluate(const planner::EvaluationContext& c, planner::Evaluation& out) override {
    inner_.evaluate(c, out);
    values.push_back(out.value);
    thetas.push_back(inner_.last().theta);
    betas.push_back(inner_.last().beta);
    lengths.push_back(inner_.last().actions);
  }
  bool provides_preferred() const override { return true; }
  std::string name() const override { return "recording"; }
  std::vector<std::int64_t> values;
  std::vector<double> thetas, betas;
  std::vector<std::size_t> lengths;

 private:
  ExplicabilityEvaluator& inner_;
};

TEST(Synthesize, IncrementalEvaluationGivesTheSameValuesAsFromScratch) {
  ExplicabilityModel model{&tiny_model(), FeatureTemplates::parse("paper"), LabelScheme::Pair};
  const ExplicabilityMode modes[] = {ExplicabilityMode::theta, ExplicabilityMode::beta, ExplicabilityMode::both};
  const auto input = problems(sanitize_build() ? 2 : 3, 31);
  for (std::size_t k = 0; k < input.size(); ++k) {
    const auto& problem = input[k];
    const planner::Task task = task_of(problem);
    {
      const ExplicabilityMode mode = modes[k % 3];
      ExplicabilityEvaluator incremental(task, problem.public_goal, model, {mode, 1.5}, true);
      ExplicabilityEvaluator scratch(task, problem.public_goal, model, {mode, 1.5}, false);
      RecordingEvaluator a(incremental), b(scratch);
      // EHC and the best-first search it falls back to hand parent data over differently.
      const auto ra = planner::enforced_hill_climbing(task, a);
      const auto rb = planner::enforced_hill_climbing(task, b);
      planner::GbfsOptions gbfs;
      gbfs.limits.max_evaluations = 150;
      planner::greedy_best_first(task, a, gbfs);
      planner::greedy_best_first(task, b, gbfs);
      ASSERT_GT(a.values.size(), 20u);
      EXPECT_EQ(a.values, b.values) << problem.problem_id;
      EXPECT_EQ(a.thetas, b.thetas);
      EXPECT_EQ(a.betas, b.betas);
      EXPECT_EQ(a.lengths, b.lengths);
      EXPECT_EQ(ra.plan, rb.plan);
    }
  }
}

void expect_incremental_matches_scratch(const crf::Model& trained, const char* templates) {
  ExplicabilityModel model{&trained, FeatureTemplates::parse(templates), LabelScheme::Pair};
  const auto problem = problems(1, 37).front();
  const planner::Task task = task_of(problem);
  ExplicabilityEvaluator incremental(task, problem.public_goal, model, {ExplicabilityMode::both, 1.0}, true);
  ExplicabilityEvaluator scratch(task, problem.public_goal, model, {ExplicabilityMode::both, 1.0}, false);
  RecordingEvaluator a(incremental), b(scratch);
  const auto ra = planner::enforced_hill_climbing(task, a);
  const auto rb = planner::enforced_hill_climbing(task, b);
  ASSERT_EQ(ra.status, planner::SearchStatus::solved);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.thetas, b.thetas);
  EXPECT_EQ(ra.plan, rb.plan);
}

TEST(Synthesize, IncrementalEvaluationMatchesFromScratchWithStepDependentFeatures) {
  ASSERT_FALSE(PlanFeaturizer(task_of(problems(1, 37).front()), {}, FeatureTemplates::parse(kPathTemplates))
                   .step_items_decompose());
  expect_incremental_matches_scratch(tiny_path_model(), kPathTemplates);
}

TEST(Synthesize, IncrementalEvaluationMatchesFromScratchWithTheOursTemplates) {
  // The pipelines' templates: targets and optimal progress read the parent's state, goal_progress
  // its h_FF(G) kept on the parent node (a wrong one is caught by the path model's test above,
  // whose model weighs hff= more).
  static const crf::Model trained = train_tiny_model(FeatureTemplates::parse("ours"));
  expect_incremental_matches_scratch(trained, "ours");
}

TEST(Synthesize, IncrementalEvaluationFromCachedIdsMatchesFromScratchWithAddedAndDeleted) {
  // Decomposing templates: steps are encoded from ids cached per operator and fact, not names.
  const char* templates = "action,action_args,state,added,deleted";
  ASSERT_TRUE(PlanFeaturizer(task_of(problems(1, 37).front()), {}, FeatureTemplates::parse(templates))
                  .step_items_decompose());
  static const crf::Model trained = train_tiny_model(FeatureTemplates::parse(templates));
  expect_incremental_matches_scratch(trained, templates);
}

// The incremental path's step scores (StepScorer: the cached action-only row plus dense fact
// rows) are Model::item_scores of the encoded step item, bit for bit, on every step of FF's plans
// and on every applicable step off them, with and without the added/deleted templates.
TEST(Synthesize, StepScoresFromCachedRowsEqualTheItemsScoresBitForBit) {
  const char* with_changes = "action,action_args,state,added,deleted";
  static const crf::Model changes_model = train_tiny_model(FeatureTemplates::parse(with_changes));
  const std::pair<const crf::Model*, const char*> cases[] = {{&tiny_model(), "paper"}, {&changes_model, with_changes}};
  for (const auto& test_case : cases) {
    // Named copies, not structured bindings: clang 14 (the sanitized CI build) does not let a
    // lambda capture a structured binding.
    const crf::Model* const model = test_case.first;
    const char* const spec = test_case.second;
    const FeatureTemplates templates = FeatureTemplates::parse(spec);
    const std::size_t L = model->label_count();
    const auto scores_of = [&](const formats::FeatureItem& item) {
      std::vector<crf::NamedAttribute> named;
      for (const auto& a : item.attributes) named.push_back({a.name, a.value});
      crf::EncodedSequence encoded;
      model->encode_item(named, encoded);
      std::vector<crf::AttributeValue> ids;
      for (std::size_t k = 0; k < encoded.attribute_ids.size(); ++k) ids.push_back({encoded.attribute_ids[k], encoded.values[k]});
      std::vector<double> row(L);
      model->item_scores(ids, row);
      return row;
    };
    std::size_t steps = 0;
    for (const auto& problem : problems(sanitize_build() ? 2 : 4, 43)) {
      const planner::Task task = task_of(problem);
      PlanFeaturizer featurizer(task, problem.public_goal, templates);
      ASSERT_TRUE(featurizer.step_items_decompose());
      StepScorer scorer(task, *model, featurizer, templates);
      planner::PlannerConfig ff;
      ff.search = "ff";
      const planner::SearchResult solved = planner::solve_task(task, ff);
      ASSERT_EQ(solved.status, planner::SearchStatus::solved);
      planner::State state = task.initial_state();
      for (const planner::OperatorId on_plan : solved.plan) {
        for (std::size_t o = 0; o < task.num_operators(); ++o) {
          const auto op = static_cast<planner::OperatorId>(o);
          if (!task.applicable(op, state)) continue;
          planner::State after = state;
          task.apply_in_place(op, after);
          const std::vector<double> expected = scores_of(featurizer.step_item(state, op, after));
          const std::vector<double> action = scores_of(featurizer.action_only_item(op));
          const std::span<const double> got = scorer.score(action, state, op, after);
          ASSERT_EQ(got.size(), L);
          for (std::size_t y = 0; y < L; ++y)
            ASSERT_EQ(std::bit_cast<std::uint64_t>(got[y]), std::bit_cast<std::uint64_t>(expected[y]))
                << spec << " " << problem.problem_id << " step " << steps << " label " << y;
          ++steps;
        }
        task.apply_in_place(on_plan, state);
      }
    }
    EXPECT_GT(steps, 100u) << spec;
  }
  // Templates whose step items depend on more than the step (goal_progress): no cached rows.
  const planner::Task task = task_of(problems(1, 43).front());
  const FeatureTemplates path = FeatureTemplates::parse(kPathTemplates);
  EXPECT_THROW(StepScorer(task, tiny_model(), PlanFeaturizer(task, {}, path), path), std::invalid_argument);
}

TEST(Synthesize, ValueCombinesRelaxedCostWithPredictedInexplicableActions) {
  const ExplicabilityObjective theta{ExplicabilityMode::theta, 1.0};
  EXPECT_EQ(combine_value(7, 1.0, 0.0, 10, theta), 7000);
  EXPECT_EQ(combine_value(7, 0.8, 0.0, 10, theta), 9000);  // two inexplicable actions of ten
  const ExplicabilityObjective beta{ExplicabilityMode::beta, 0.5};
  EXPECT_EQ(combine_value(7, 0.0, 0.5, 9, beta), 7000 + 2500);  // (9 + 1) · 0.5 unpredictable, α = 0.5
  const ExplicabilityObjective both{ExplicabilityMode::both, 1.0};
  EXPECT_EQ(combine_value(3, 0.5, 1.0, 4, both), 3000 + 1000);
  EXPECT_EQ(combine_value(planner::kInfiniteCost, 1, 1, 1, theta), planner::kInfiniteCost);
}

TEST(Synthesize, PredictionsMatchTheScoreStageOnTheFinalPlan) {
  // At a goal the relaxed suffix is empty, so the evaluator's θ, β are the score stage's.
  const auto problem = problems(1, 43).front();
  const planner::Task task = task_of(problem);
  ExplicabilityModel model{&tiny_model(), FeatureTemplates::parse("paper"), LabelScheme::Pair};
  ExplicabilityEvaluator evaluator(task, problem.public_goal, model, {ExplicabilityMode::theta, 1.0});
  RecordingEvaluator recording(evaluator);
  const auto r = planner::enforced_hill_climbing(task, recording);
  ASSERT_EQ(r.status, planner::SearchStatus::solved);
  PlanFeaturizer featurizer(task, problem.public_goal, model.templates);
  const auto labels = predict_labels(tiny_model(), featurizer.featurize(r.plan), LabelScheme::Pair);
  EXPECT_EQ(recording.lengths.back(), r.plan.size());
  EXPECT_DOUBLE_EQ(recording.thetas.back(), measures::explicability(labels));
  EXPECT_DOUBLE_EQ(recording.betas.back(), measures::predictability(labels));
}

TEST(Synthesize, StageKeepsInputOrderAndIsReproducibleAcrossThreadCounts) {
  const auto input = problems(sanitize_build() ? 3 : 6, 59);
  auto run = [&](unsigned threads) {
    formats::VectorSource<formats::Problem> in(input);
    formats::VectorSink<formats::Plan> out;
    SynthesizeParameters p = parameters(ExplicabilityMode::both, 1.0);
    p.threads = threads;
    synthesize(in, tiny_model(), out, p);
    EXPECT_TRUE(out.closed);
    return out.records;
  };
  const auto one = run(1), two = run(2);
  ASSERT_EQ(one.size(), input.size());
  ASSERT_EQ(two.size(), input.size());
  for (std::size_t k = 0; k < input.size(); ++k) {
    EXPECT_EQ(one[k].problem.problem_id, input[k].problem_id);
    EXPECT_EQ(one[k].actions, two[k].actions);
    EXPECT_EQ(one[k].statistics.evaluations, two[k].statistics.evaluations);
    EXPECT_EQ(one[k].statistics.wall_seconds, 0.0);
  }
}

TEST(Synthesize, RejectsBadParameters) {
  formats::VectorSource<formats::Problem> in(problems(1, 3));
  formats::VectorSink<formats::Plan> out;
  EXPECT_THROW(synthesize(in, tiny_model(), out, parameters(ExplicabilityMode::theta, -1.0)), std::invalid_argument);
  SynthesizeParameters p = parameters(ExplicabilityMode::theta, 1.0);
  p.explicability = "nope";
  EXPECT_THROW(synthesize(in, tiny_model(), out, p), std::invalid_argument);
  EXPECT_THROW(parse_explicability_mode("gamma"), std::invalid_argument);
  EXPECT_EQ(parse_explicability_mode("beta"), ExplicabilityMode::beta);
}

}  // namespace
}  // namespace explica::stages
