// The cv stage: folds grouped by source problem (permuted copies never straddle folds), the
// candidate grid and its choice, and the same bytes for any thread count.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "crf/cross_validation.hpp"
#include "crf/feature_sequence_data.hpp"
#include "formats/binary_codec.hpp"
#include "formats/memory_stream.hpp"
#include "stages/cv.hpp"
#include "stages/featurize.hpp"
#include "stages/permute.hpp"
#include "tests/stages/rover_corpus.hpp"

namespace explica::stages {
namespace {

std::vector<formats::FeatureSequence> featurized(const std::vector<formats::LabeledPlan>& plans,
                                                 const std::string& templates = "paper") {
  formats::VectorSource<formats::LabeledPlan> in(plans);
  formats::VectorSink<formats::FeatureSequence> out;
  featurize(in, out, FeaturizeParameters{FeatureTemplates::parse(templates), LabelScheme::Pair, 1});
  return out.records;
}

std::vector<formats::LabeledPlan> permuted(const std::vector<formats::LabeledPlan>& plans, std::uint32_t per_plan) {
  formats::VectorSource<formats::LabeledPlan> in(plans);
  formats::VectorSink<formats::LabeledPlan> out;
  permute(in, out, {.per_plan = per_plan, .seed = 3, .keep_original = true});
  return out.records;
}

CvParameters quick(std::uint32_t folds, std::vector<double> grid) {
  CvParameters p;
  p.folds = folds;
  p.seed = 11;
  p.c2_grid = std::move(grid);
  p.trainer.max_iterations = 25;
  p.threads = 1;
  return p;
}

std::vector<formats::CvResult> cv_of(const std::vector<formats::FeatureSequence>& sequences, const CvParameters& p) {
  formats::VectorSource<formats::FeatureSequence> in(sequences);
  return cross_validate_sequences(in, p);
}

// The source problem of a problem id: a permuted copy is "<source>~p<n>".
std::string source_of(const std::string& problem_id) { return problem_id.substr(0, problem_id.find('~')); }

TEST(CvStage, PermutedCopiesOfOneProblemNeverStraddleFolds) {
  const auto corpus = test::rover_corpus(12, 41);
  const auto copies = permuted(corpus, 3);
  ASSERT_EQ(copies.size(), 12u * 4u);
  const auto sequences = featurized(copies);
  std::map<std::string, std::string> source_of_plan;  // plan id -> source problem id
  for (const auto& c : copies) source_of_plan[c.plan.plan_id] = source_of(c.plan.problem.problem_id);
  ASSERT_EQ(source_of_plan.size(), 48u);
  // The source problem travels with every copy: permute copies group_id, featurize keeps it.
  for (const auto& s : sequences) EXPECT_EQ(s.group_id, source_of_plan.at(s.sequence_id)) << s.sequence_id;

  // The stage's folds (crf::assign_group_folds on the same data): every copy in its source's fold.
  formats::VectorSource<formats::FeatureSequence> in(sequences);
  const crf::Dataset data = crf::read_feature_sequences(in);
  const auto fold_of = crf::assign_group_folds(data, 4, 11);
  std::map<std::string, std::set<std::uint32_t>> folds_of_source;
  for (std::size_t s = 0; s < data.sequence_count(); ++s) folds_of_source[source_of_plan.at(data.sequence_ids[s])].insert(fold_of[s]);
  ASSERT_EQ(folds_of_source.size(), 12u);
  for (const auto& [source, folds] : folds_of_source) EXPECT_EQ(folds.size(), 1u) << source << " straddles folds";

  // And what the stage writes says the same: each fold tests whole groups (4 plans each), no
  // group is tested twice, every group is tested once.
  const auto results = cv_of(sequences, quick(4, {1.0}));
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].groups, 12u);
  EXPECT_EQ(results[0].sequences, 48u);
  std::set<std::string> tested;
  for (const auto& fold : results[0].per_fold) {
    EXPECT_EQ(fold.test_sequences, 4u * fold.test_groups.size()) << "fold " << fold.fold << " split a group";
    EXPECT_EQ(fold.train_sequences + fold.test_sequences, 48u);
    for (const auto& g : fold.test_groups) {
      EXPECT_TRUE(tested.insert(g).second) << g << " tested in two folds";
      EXPECT_EQ(g.find('~'), std::string::npos) << g << " is a copy, not a source problem";
    }
  }
  EXPECT_EQ(tested.size(), 12u);
}

// Items whose label is a function of one attribute: every c2 in a small grid learns it exactly.
std::vector<formats::FeatureSequence> learnable_corpus() {
  std::vector<formats::FeatureSequence> out;
  for (int p = 0; p < 12; ++p) {
    formats::FeatureSequence s;
    s.sequence_id = "s" + std::to_string(p);
    s.group_id = "g" + std::to_string(p / 2);
    s.templates = "action";
    s.items.push_back({{{"a=START", 1}}, "START>C"});
    for (int i = 0; i < 4 + p % 3; ++i) {
      const bool collect = (i + p) % 2 == 0;
      s.items.push_back({{{collect ? "a=load" : "a=wait", 1}}, collect ? "C>S" : "->-"});
    }
    out.push_back(std::move(s));
  }
  return out;
}

TEST(CvStage, OneCandidateIsSelectedAndEqualScoresGoToTheLargerC2) {
  const auto results = cv_of(learnable_corpus(), quick(3, {0.01, 0.1}));
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].candidate, "templates=action c2=0.01");
  EXPECT_EQ(results[1].candidate, "templates=action c2=0.1");
  for (const auto& r : results) {
    EXPECT_DOUBLE_EQ(r.accuracy.mean, 1.0) << r.candidate;
    EXPECT_DOUBLE_EQ(r.accuracy.sd, 0.0);
    EXPECT_DOUBLE_EQ(r.theta_error.mean, 0.0) << "perfect labels, so θ_CRF = θ*";
    EXPECT_DOUBLE_EQ(r.beta_error.mean, 0.0);
    EXPECT_EQ(r.per_fold.size(), 3u);
    EXPECT_EQ(r.label_scheme, "pair");
  }
  EXPECT_FALSE(results[0].selected);
  EXPECT_TRUE(results[1].selected) << "a tie goes to the more regularized model";
  EXPECT_EQ(&selected_candidate(results, "mem"), &results[1]);
}

TEST(CvStage, TheBestMeanWinsWhereverItIsInTheGrid) {
  // Action names alone cannot tell a move towards a resource from one towards a storage area;
  // our templates can (their `targets` compute it).  The better set wins though listed second.
  const auto corpus = test::rover_corpus(10, 13);
  for (const std::string criterion : {"accuracy", "theta_error"}) {
    auto p = quick(2, {1.0});
    p.criterion = criterion;
    p.templates_grid = parse_templates_grid("action|ours");
    formats::VectorSource<formats::LabeledPlan> in(corpus);
    const auto results = cross_validate_plans(in, p);
    ASSERT_EQ(results.size(), 2u);
    EXPECT_LT(results[0].accuracy.mean, results[1].accuracy.mean);
    EXPECT_GT(results[0].theta_error.mean, results[1].theta_error.mean);
    EXPECT_FALSE(results[0].selected) << criterion;
    EXPECT_TRUE(results[1].selected) << criterion;
    EXPECT_EQ(results[1].criterion, criterion);
  }
}

TEST(CvStage, SameBytesForAnyThreadCount) {
  const auto sequences = featurized(test::rover_corpus(10, 7));
  auto p = quick(3, {0.1, 1.0});
  const auto one = cv_of(sequences, p);
  p.threads = 3;
  const auto three = cv_of(sequences, p);
  ASSERT_EQ(one.size(), three.size());
  for (std::size_t k = 0; k < one.size(); ++k)
    EXPECT_EQ(formats::encode_record(one[k]), formats::encode_record(three[k])) << one[k].candidate;
}

TEST(CvStage, PlansAreFeaturizedWithEveryTemplateSetOnTheSameFolds) {
  const auto corpus = test::rover_corpus(8, 5);
  auto p = quick(2, {1.0});
  p.templates_grid = parse_templates_grid("paper|ours");
  formats::VectorSource<formats::LabeledPlan> in(corpus);
  const auto results = cross_validate_plans(in, p);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].candidate, "templates=paper c2=1");
  EXPECT_EQ(results[1].candidate, "templates=ours c2=1");
  EXPECT_EQ(results[1].templates, FeatureTemplates::parse("ours").spec());
  for (std::size_t f = 0; f < 2; ++f) EXPECT_EQ(results[0].per_fold[f].test_groups, results[1].per_fold[f].test_groups);
  EXPECT_EQ(int(results[0].selected) + int(results[1].selected), 1);
}

TEST(CvStage, RefusesWhatCannotBeCrossValidated) {
  auto sequences = learnable_corpus();
  EXPECT_THROW(cv_of(sequences, quick(7, {1.0})), std::invalid_argument);  // 6 groups, 7 folds
  sequences[3].items[1].label.clear();
  EXPECT_THROW(cv_of(sequences, quick(2, {1.0})), std::invalid_argument);  // an unlabeled item
  auto current_only = learnable_corpus();
  for (auto& s : current_only)
    for (auto& item : s.items) item.label = item.label.substr(0, item.label.find('>'));
  auto p = quick(2, {1.0});
  p.criterion = "beta_error";
  EXPECT_THROW(cv_of(current_only, p), std::invalid_argument);  // no β without next labels
  p.criterion = "accuracy";
  const auto results = cv_of(current_only, p);
  EXPECT_EQ(results[0].label_scheme, "current");
  EXPECT_NE(results[0].beta_error.mean, results[0].beta_error.mean) << "β error is undefined (NaN)";
}

TEST(CvGrids, ParseAndRefuse) {
  EXPECT_EQ(parse_c2_grid("0.01,0.1, 1,10"), (std::vector<double>{0.01, 0.1, 1, 10}));
  for (const char* bad : {"", "1,,2", "-1", "nan", "1,1", "1;2", "inf"}) EXPECT_THROW(parse_c2_grid(bad), std::invalid_argument) << bad;
  EXPECT_EQ(parse_templates_grid("paper|ours|action,lifted").size(), 3u);
  for (const char* bad : {"", "paper|", "paper|paper", "pap"}) EXPECT_THROW(parse_templates_grid(bad), std::invalid_argument) << bad;
  EXPECT_NO_THROW(check_cv_criterion("beta_error"));
  EXPECT_THROW(check_cv_criterion("f1"), std::invalid_argument);
  EXPECT_EQ(templates_name(FeatureTemplates::parse("ours").spec()), "ours");
  EXPECT_EQ(templates_name("action,lifted"), "action,lifted");
}

}  // namespace
}  // namespace explica::stages
