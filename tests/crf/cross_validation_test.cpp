// Grouped cross-validation: groups never straddle folds, folds are balanced and reproducible.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "crf/cross_validation.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

TEST(GroupFolds, AGroupNeverStraddlesFolds) {
  const Dataset data = testing::random_dataset(51, 60, 5, 6, 3, false);  // groups g0..g4
  const auto folds = assign_group_folds(data, 3, 7);
  std::map<std::string, std::set<std::uint32_t>> folds_of_group;
  for (std::size_t s = 0; s < data.sequence_count(); ++s) folds_of_group[data.group_ids[s]].insert(folds[s]);
  for (const auto& [group, f] : folds_of_group) EXPECT_EQ(f.size(), 1u) << group;
  std::set<std::uint32_t> used(folds.begin(), folds.end());
  EXPECT_EQ(used.size(), 3u);
  EXPECT_EQ(assign_group_folds(data, 3, 7), folds);
  EXPECT_THROW(assign_group_folds(data, 6, 7), std::invalid_argument);  // 5 groups, 6 folds
}

TEST(CrossValidate, ReportsEveryFoldAndTheSpread) {
  const Dataset data = testing::random_dataset(52, 50, 5, 6, 3, false);
  CrossValidationOptions options;
  options.folds = 5;
  options.trainer.max_iterations = 10;
  const auto result = cross_validate(data, options);
  ASSERT_EQ(result.folds.size(), 5u);
  std::size_t tested = 0;
  for (const auto& f : result.folds) {
    tested += f.test_sequences;
    EXPECT_EQ(f.test_groups, 1u);
    EXPECT_EQ(f.train_sequences + f.test_sequences, data.sequence_count());
  }
  EXPECT_EQ(tested, data.sequence_count());
  EXPECT_GT(result.accuracy.mean, 0.0);
  EXPECT_GE(result.accuracy.sd, 0.0);
  EXPECT_FALSE(result.labels.empty());
}

TEST(MeanSd, SampleStandardDeviation) {
  const MeanSd m = mean_sd({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.sd, 1.2909944487358056, 1e-12);
}

}  // namespace
}  // namespace explica::crf
