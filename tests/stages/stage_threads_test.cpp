// featurize, label and score run on the ordered worker pool: their output must be the same bytes
// for 1, 2 and 3 threads (a user reruns a pipeline on another machine and gets the same files),
// and the label stage's bounded distance cache must not change a label when a layout comes back
// after it was evicted.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formats/binary_codec.hpp"
#include "formats/memory_stream.hpp"
#include "stages/featurize.hpp"
#include "stages/label.hpp"
#include "stages/rover/rover_generator.hpp"
#include "stages/rover/rover_solver.hpp"
#include "stages/score.hpp"
#include "stages/train.hpp"
#include "tests/stages/rover_corpus.hpp"

namespace explica::stages {
namespace {

template <class R>
std::vector<std::string> bytes_of(const std::vector<R>& records) {
  std::vector<std::string> out;
  for (const auto& r : records) out.push_back(formats::encode_record(r));
  return out;
}

std::vector<formats::FeatureSequence> featurized(const std::vector<formats::LabeledPlan>& corpus, unsigned threads,
                                                 const std::string& templates = "ours") {
  formats::VectorSource<formats::LabeledPlan> in(corpus);
  formats::VectorSink<formats::FeatureSequence> out;
  FeaturizeParameters p{FeatureTemplates::parse(templates), LabelScheme::Pair};
  p.threads = threads;
  featurize(in, out, p);
  EXPECT_TRUE(out.closed);
  return out.records;
}

TEST(StageThreads, FeaturizeBytesDoNotDependOnThreadCount) {
  const auto corpus = test::rover_corpus(12, 23);
  const auto one = bytes_of(featurized(corpus, 1));
  ASSERT_EQ(one.size(), corpus.size());
  EXPECT_EQ(bytes_of(featurized(corpus, 2)), one);
  EXPECT_EQ(bytes_of(featurized(corpus, 3)), one);
}

TEST(StageThreads, FeaturizeErrorNamesTheFirstBadPlanWhateverTheThreads) {
  auto corpus = test::rover_corpus(6, 29);
  corpus[2].plan.actions.push_back("(no-such-action)");
  corpus[4].plan.actions.push_back("(no-such-action)");
  for (unsigned threads : {1u, 3u}) {
    try {
      featurized(corpus, threads);
      ADD_FAILURE() << "a plan with an unknown action was featurized";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(corpus[2].plan.plan_id), std::string::npos) << e.what();
    }
  }
}

// Rover plans over more layouts than the labeler keeps tables for, the first layouts coming back
// at the end (after their tables were evicted), one unsolved plan in between.
std::vector<formats::Plan> rover_plans() {
  const rover::RoverProblemGenerator generator({}, 4);
  std::vector<formats::Plan> plans;
  for (std::uint64_t index : {0, 1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0, 1}) {
    formats::Plan plan;
    plan.problem = generator.problem(index);
    plan.plan_id = plan.problem.problem_id + "/optimal#" + std::to_string(plans.size());
    plan.status = "solved";
    plan.actions = *rover::optimal_plan(rover::layout_of(plan.problem), rover::RoverGoal::full_goal);
    plans.push_back(std::move(plan));
  }
  plans[5].status = "unsolvable";
  plans[5].actions.clear();
  return plans;
}

std::vector<formats::LabeledPlan> labeled(unsigned threads, LabelSummary& summary) {
  formats::VectorSource<formats::Plan> in(rover_plans());
  formats::VectorSink<formats::LabeledPlan> out;
  LabelParameters p;
  p.threads = threads;
  summary = label(in, out, p);
  EXPECT_TRUE(out.closed);
  return out.records;
}

TEST(StageThreads, LabelBytesDoNotDependOnThreadCountOrCacheEvictions) {
  LabelSummary summary;
  const auto records = labeled(1, summary);
  EXPECT_EQ(summary.labeled, 14u);
  EXPECT_EQ(summary.skipped_unsolved, 1u);
  ASSERT_EQ(records.size(), 14u);
  // Each label list is what a fresh labeler (an empty cache) gives for that plan alone.
  const auto plans = rover_plans();
  for (std::size_t i = 0, k = 0; i < plans.size(); ++i) {
    if (plans[i].status != "solved") continue;
    formats::LabeledPlan alone;
    alone.plan = plans[i];
    alone.labels = make_plan_labeler(LabelParameters{})->label(plans[i]);
    alone.labeler = "rover-oracle";
    EXPECT_EQ(formats::encode_record(alone), formats::encode_record(records[k])) << plans[i].plan_id;
    ++k;
  }
  const auto one = bytes_of(records);
  for (unsigned threads : {2u, 3u}) {
    LabelSummary s;
    EXPECT_EQ(bytes_of(labeled(threads, s)), one) << threads << " threads";
    EXPECT_EQ(s.labeled, 14u);
    EXPECT_EQ(s.skipped_unsolved, 1u);
  }
}

TEST(StageThreads, ScoreBytesDoNotDependOnThreadCount) {
  const auto corpus = test::rover_corpus(10, 31);
  formats::VectorSource<formats::FeatureSequence> sequences(featurized(corpus, 1, "paper"));
  crf::TrainerOptions options;
  options.max_iterations = 20;
  const auto model = train(sequences, options).model;
  auto scored = [&](unsigned threads) {
    formats::VectorSource<formats::LabeledPlan> in(corpus);
    formats::VectorSink<formats::Score> out;
    ScoreParameters p;
    p.templates = FeatureTemplates::parse("paper");
    p.model_id = "test-model";
    p.threads = threads;
    score(in, model, out, p);
    EXPECT_TRUE(out.closed);
    return bytes_of(out.records);
  };
  const auto one = scored(1);
  ASSERT_EQ(one.size(), corpus.size());
  EXPECT_EQ(scored(2), one);
  EXPECT_EQ(scored(3), one);
}

}  // namespace
}  // namespace explica::stages
