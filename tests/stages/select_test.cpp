#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "formats/binary_codec.hpp"
#include "formats/memory_stream.hpp"
#include "stages/record_types.hpp"
#include "stages/select.hpp"

namespace explica::stages {
namespace {

formats::Score candidate(std::string set, std::string id, double theta, double theta_true, double beta = 0.5,
                         double beta_true = 0.5, std::uint64_t length = 10) {
  formats::Score s;
  s.candidate_set = std::move(set);
  s.plan_id = std::move(id);
  s.theta = theta;
  s.theta_true = theta_true;
  s.beta = beta;
  s.beta_true = beta_true;
  s.plan_length = length;
  s.plan_cost = static_cast<double>(length);
  return s;
}

const Selection& find(const std::vector<Selection>& all, const std::string& method, const std::string& by = "theta") {
  auto it = std::find_if(all.begin(), all.end(), [&](const Selection& s) {
    return s.method == method && (method == "rand" || s.by == by);
  });
  EXPECT_NE(it, all.end()) << method << " " << by;
  return *it;
}

TEST(Select, ExpdTakesTheHighestPredictionOracleTheHighestGroundTruth) {
  // The model likes p2, but the human (ground truth) prefers p3.
  const std::vector<formats::Score> set = {candidate("g1", "p1", 0.50, 0.70), candidate("g1", "p2", 0.90, 0.60),
                                           candidate("g1", "p3", 0.80, 0.95)};
  const auto chosen = select_from_set(set, {});
  ASSERT_EQ(chosen.size(), 3u);
  EXPECT_EQ(chosen[0].method, "expd");
  EXPECT_EQ(chosen[1].method, "oracle");
  EXPECT_EQ(chosen[2].method, "rand");
  EXPECT_EQ(find(chosen, "expd").plan_id, "p2");
  EXPECT_DOUBLE_EQ(find(chosen, "expd").theta_true, 0.60);  // what the experiment compares
  EXPECT_EQ(find(chosen, "oracle").plan_id, "p3");
  EXPECT_DOUBLE_EQ(find(chosen, "oracle").theta_true, 0.95);
  for (const auto& s : chosen) {
    EXPECT_EQ(s.candidate_set, "g1");
    EXPECT_EQ(s.candidates, 3u);
  }
}

TEST(Select, ByBetaUsesPredictability) {
  const std::vector<formats::Score> set = {candidate("g", "a", 0.9, 0.9, 0.2, 0.8), candidate("g", "b", 0.1, 0.1, 0.7, 0.3)};
  SelectParameters p;
  p.by = {"theta", "beta"};
  const auto chosen = select_from_set(set, p);
  ASSERT_EQ(chosen.size(), 5u);
  EXPECT_EQ(find(chosen, "expd", "theta").plan_id, "a");
  EXPECT_EQ(find(chosen, "expd", "beta").plan_id, "b");
  EXPECT_EQ(find(chosen, "oracle", "beta").plan_id, "a");
  EXPECT_EQ(find(chosen, "rand").by, "");
}

TEST(Select, TiesGoToTheShorterPlanThenTheSmallerPlanId) {
  const std::vector<formats::Score> set = {candidate("g", "z-long", 0.8, 0.8, 0.5, 0.5, 12),
                                           candidate("g", "y-short", 0.8, 0.8, 0.5, 0.5, 9),
                                           candidate("g", "x-short", 0.8, 0.8, 0.5, 0.5, 9)};
  const auto chosen = select_from_set(set, {});
  EXPECT_EQ(find(chosen, "expd").plan_id, "x-short");
  EXPECT_EQ(find(chosen, "oracle").plan_id, "x-short");
}

TEST(Select, UndefinedPredictionsRankLowest) {
  const std::vector<formats::Score> set = {candidate("g", "a", formats::kUndefined, 0.5),
                                           candidate("g", "b", 0.1, 0.5)};
  EXPECT_EQ(find(select_from_set(set, {}), "expd").plan_id, "b");
}

TEST(Select, OracleNeedsGroundTruth) {
  const std::vector<formats::Score> set = {candidate("g", "a", 0.5, 0.5), candidate("g", "b", 0.6, formats::kUndefined)};
  try {
    select_from_set(set, {});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plan b"), std::string::npos) << e.what();
  }
  SelectParameters without_oracle;
  without_oracle.methods = {"expd", "rand"};
  EXPECT_EQ(select_from_set(set, without_oracle).size(), 2u);
}

TEST(Select, RandomChoiceIsSeededAndIgnoresArrivalOrder) {
  std::vector<formats::Score> set;
  for (int k = 0; k < 7; ++k) set.push_back(candidate("layout-3", "p" + std::to_string(k), 0.1 * k, 0.1 * k));
  std::vector<formats::Score> reversed(set.rbegin(), set.rend());
  SelectParameters p;
  p.methods = {"rand"};
  p.seed = 42;
  const auto a = select_from_set(set, p), b = select_from_set(reversed, p);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].plan_id, b[0].plan_id);
  EXPECT_EQ(a[0].seed, b[0].seed);
  EXPECT_NE(a[0].seed, 0u);
}

TEST(Select, RandomChoiceIsUniformAcrossSets) {
  SelectParameters p;
  p.methods = {"rand"};
  p.seed = 9;
  std::map<std::string, int> counts;
  const int sets = 600;
  for (int s = 0; s < sets; ++s) {
    const std::string name = "set" + std::to_string(s);
    const std::vector<formats::Score> set = {candidate(name, "a", 0, 0), candidate(name, "b", 0, 0),
                                             candidate(name, "c", 0, 0)};
    ++counts[select_from_set(set, p)[0].plan_id];
  }
  ASSERT_EQ(counts.size(), 3u);
  for (const auto& [id, n] : counts) EXPECT_NEAR(n, sets / 3, 60) << id;  // > 5 standard deviations apart otherwise
  // Another seed draws differently.
  p.seed = 10;
  int same = 0;
  SelectParameters q = p;
  q.seed = 9;
  for (int s = 0; s < 50; ++s) {
    const std::string name = "set" + std::to_string(s);
    const std::vector<formats::Score> set = {candidate(name, "a", 0, 0), candidate(name, "b", 0, 0),
                                             candidate(name, "c", 0, 0)};
    same += select_from_set(set, p)[0].plan_id == select_from_set(set, q)[0].plan_id;
  }
  EXPECT_LT(same, 40);
}

TEST(Select, StreamsContiguousSetsInOrder) {
  formats::VectorSource<formats::Score> in({candidate("g1", "a", 0.2, 0.9), candidate("g1", "b", 0.8, 0.1),
                                            candidate("g2", "c", 0.5, 0.5), candidate("g3", "d", 0.1, 0.2),
                                            candidate("g3", "e", 0.3, 0.1)});
  formats::VectorSink<Selection> out;
  SelectParameters p;
  p.methods = {"expd", "oracle"};
  select(in, out, p);
  ASSERT_TRUE(out.closed);
  ASSERT_EQ(out.records.size(), 6u);
  const std::vector<std::string> expected = {"b", "a", "c", "c", "e", "d"};
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(out.records[k].plan_id, expected[k]) << k;
  EXPECT_EQ(out.records[2].candidate_set, "g2");
  EXPECT_EQ(out.records[2].candidates, 1u);
}

TEST(Select, ASetThatReappearsIsAnError) {
  formats::VectorSource<formats::Score> in(
      {candidate("g1", "a", 0.2, 0.9), candidate("g2", "b", 0.8, 0.1), candidate("g1", "c", 0.5, 0.5)});
  formats::VectorSink<Selection> out;
  try {
    select(in, out, {});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("g1 reappears"), std::string::npos) << e.what();
  }
}

TEST(Select, RejectsMissingSetsAndBadParameters) {
  formats::VectorSink<Selection> out;
  formats::VectorSource<formats::Score> unnamed({candidate("", "a", 0.2, 0.9)});
  EXPECT_THROW(select(unnamed, out, {}), std::invalid_argument);
  const std::vector<formats::Score> set = {candidate("g", "a", 0.5, 0.5)};
  SelectParameters p;
  p.by = {"gamma"};
  EXPECT_THROW(select_from_set(set, p), std::invalid_argument);
  p = {};
  p.methods = {"best"};
  EXPECT_THROW(select_from_set(set, p), std::invalid_argument);
  EXPECT_THROW(select_from_set({candidate("g", "a", 0, 0), candidate("g", "a", 0, 0)}, {}), std::invalid_argument);
}

TEST(Select, SelectionIsARegisteredRecordType) {
  const auto* info = record_types().find("Selection");
  ASSERT_NE(info, nullptr);
  Selection s;
  s.candidate_set = "g";
  s.plan_id = "p";
  s.theta_true = 0.75;
  const auto back = formats::decode_record<Selection>(formats::encode_record(s));
  EXPECT_EQ(back.plan_id, "p");
  EXPECT_DOUBLE_EQ(back.theta_true, 0.75);
}

}  // namespace
}  // namespace explica::stages
