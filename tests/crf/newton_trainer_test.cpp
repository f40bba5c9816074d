// The trust-region Newton trainer: exact Hessian-vector products against finite differences of
// the gradient, the CHOLMOD Fisher preconditioner, TRON against L-BFGS, determinism, options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ostream>

#include "crf/chain_hessian.hpp"
#include "crf/chain_objective.hpp"
#include "crf/sparse_fisher_preconditioner.hpp"
#include "crf/trainer.hpp"
#include "crf/trust_region_newton.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

using testing::random_dataset;
using testing::random_weights;

double norm(std::span<const double> v) {
  double s = 0;
  for (const double x : v) s += x * x;
  return std::sqrt(s);
}

double dot(std::span<const double> a, std::span<const double> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

struct FeatureCase {
  const char* name;
  FeatureOptions features;
};

void PrintTo(const FeatureCase& c, std::ostream* out) { *out << c.name; }

FeatureOptions make_features(bool all_states, bool all_transitions, bool start_end) {
  FeatureOptions f;
  f.all_state_pairs = all_states;
  f.all_transitions = all_transitions;
  f.start_end_transitions = start_end;
  return f;
}

std::vector<double> without_disabled(std::vector<double> v, const std::vector<std::uint32_t>& disabled) {
  for (const auto f : disabled) v[f] = 0;
  return v;
}

// A data set's features and disabled features, and its Hessian at random weights (disabled at 0).
struct HessianAt {
  FeatureIndex index;
  std::vector<std::uint32_t> disabled;
  std::vector<double> w;
  ChainHessian hessian;
  HessianAt(const Dataset& data, const FeatureOptions& features, double c2, std::uint32_t seed, double scale,
            unsigned threads = 1)
      : index(build_feature_index(data, all_sequences(data), features)),
        disabled(disabled_features(data, all_sequences(data), index, features)),
        w(without_disabled(random_weights(seed, index.feature_count(), scale), disabled)),
        hessian(data, all_sequences(data), index, c2, threads, disabled) {
    hessian.set_point(w);
  }
};

class HessianCheck : public ::testing::TestWithParam<FeatureCase> {};

// H v must be the derivative of the gradient along v: (g(w + h v) - g(w - h v)) / 2h.
TEST_P(HessianCheck, ProductsMatchFiniteDifferencesOfTheGradient) {
  const Dataset data = random_dataset(31, 14, 7, 6, 4, /*real_values=*/true);
  HessianAt at(data, GetParam().features, 0.3, 32, 0.7);
  const std::vector<double>& w = at.w;
  ChainObjective objective(data, all_sequences(data), at.index, 0.3, 1, at.disabled);
  const std::size_t n = w.size();
  std::vector<double> up(n), down(n), x(n), hv(n);
  // Random directions and every coordinate direction (all columns of H).
  std::vector<std::vector<double>> directions;
  for (std::uint32_t seed = 0; seed < 3; ++seed) directions.push_back(random_weights(40 + seed, n));
  for (std::size_t f = 0; f < n; ++f) {
    directions.emplace_back(n, 0.0);
    directions.back()[f] = 1;
  }
  for (auto& v : directions) {
    const std::vector<double> v_masked = without_disabled(v, at.disabled);
    at.hessian.multiply(v, hv);
    const double h = 1e-5;
    for (std::size_t i = 0; i < n; ++i) x[i] = w[i] + h * v_masked[i];
    objective.evaluate(x, up);
    for (std::size_t i = 0; i < n; ++i) x[i] = w[i] - h * v_masked[i];
    objective.evaluate(x, down);
    const double scale = std::max(1.0, norm(hv));
    for (std::size_t i = 0; i < n; ++i)
      ASSERT_NEAR(hv[i], (up[i] - down[i]) / (2 * h), 2e-6 * scale) << "component " << i;
    for (const auto f : at.disabled) EXPECT_EQ(hv[f], 0.0) << "disabled feature " << f;
  }
}

INSTANTIATE_TEST_SUITE_P(
    FeatureSets, HessianCheck,
    ::testing::Values(FeatureCase{"all_transitions_start_end", make_features(false, true, true)},
                      FeatureCase{"crfsuite_features_with_disabled", make_features(false, false, false)},
                      FeatureCase{"all_state_pairs_seen_transitions_start_end", make_features(true, false, true)}),
    [](const ::testing::TestParamInfo<FeatureCase>& param) { return std::string(param.param.name); });

TEST(ChainHessian, IsSymmetricAndStableOnAThreeThousandItemChain) {
  // One long chain with large weights: the scaled recursions must not overflow, and u'Hv = v'Hu.
  DatasetBuilder builder;
  std::mt19937 rng(5);
  for (int t = 0; t < 3000; ++t) {
    const std::vector<NamedAttribute> item{{rng() % 2 ? "p" : "q", 1.0}, {"bias", 0.5}};
    builder.add_item(item, rng() % 3 == 0 ? "A" : (rng() % 2 ? "B" : "C"));
  }
  builder.end_sequence();
  const Dataset chain = builder.finish();
  const FeatureIndex index = build_feature_index(chain, all_sequences(chain), {});
  ChainHessian hessian(chain, all_sequences(chain), index, 1.0, 1);
  ChainObjective objective(chain, all_sequences(chain), index, 1.0, 1);
  const std::vector<double> w = random_weights(34, index.feature_count(), 3.0);
  hessian.set_point(w);
  const auto u = random_weights(35, w.size()), v = random_weights(36, w.size());
  std::vector<double> hu(w.size()), hv(w.size());
  hessian.multiply(u, hu);
  hessian.multiply(v, hv);
  for (const double x : hv) ASSERT_TRUE(std::isfinite(x));
  EXPECT_NEAR(dot(u, hv), dot(v, hu), 1e-9 * std::abs(dot(u, hv)));
  // Positive definite (c2 > 0): v'Hv >= 2 c2 |v|^2.
  EXPECT_GE(dot(v, hv), 2.0 * dot(v, v) * (1 - 1e-12));
  // And still the derivative of the gradient.
  std::vector<double> x(w.size()), up(w.size()), down(w.size());
  const double h = 1e-6;
  for (std::size_t i = 0; i < w.size(); ++i) x[i] = w[i] + h * v[i];
  objective.evaluate(x, up);
  for (std::size_t i = 0; i < w.size(); ++i) x[i] = w[i] - h * v[i];
  objective.evaluate(x, down);
  for (std::size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(hv[i], (up[i] - down[i]) / (2 * h), 1e-5 * std::max(1.0, norm(hv))) << i;
}

TEST(ChainHessian, SameBitsForAnyThreadCount) {
  const Dataset data = random_dataset(37, 50, 8, 9, 4, true);
  HessianAt one(data, {}, 1.0, 38, 0.8, 1);
  const auto v = random_weights(39, one.index.feature_count());
  std::vector<double> reference(v.size()), product(v.size());
  one.hessian.multiply(v, reference);
  for (unsigned threads : {2u, 3u, 4u, 5u, 8u, 16u}) {
    HessianAt many(data, {}, 1.0, 38, 0.8, threads);
    many.hessian.multiply(v, product);
    EXPECT_TRUE(testing::same_bytes(product, reference)) << threads << " threads";
  }
}

TEST(SparseFisherPreconditioner, SolvesItsSystemToRoundOff) {
  for (const auto& features : {make_features(false, true, true), make_features(false, false, false)}) {
    const Dataset data = random_dataset(41, 30, 6, 8, 4, true);
    HessianAt at(data, features, 0.5, 42, 1.0);
    SparseFisherPreconditioner fisher(at.hessian);
    fisher.factorize();
    const auto b = random_weights(43, at.index.feature_count());
    std::vector<double> x(b.size()), mx(b.size()), residual(b.size());
    fisher.solve(b, x);
    fisher.multiply(x, mx);
    for (std::size_t i = 0; i < b.size(); ++i) residual[i] = mx[i] - b[i];
    EXPECT_LT(norm(residual), 1e-12 * norm(b));
    EXPECT_GT(dot(x, b), 0.0);  // M^-1 is positive definite
    const auto& stats = fisher.statistics();
    EXPECT_EQ(stats.dimension, at.index.feature_count());
    EXPECT_EQ(stats.factorizations, 1);
    // Block diagonal by attribute: factoring adds no fill-in.
    EXPECT_EQ(stats.factor_nonzeros, double(stats.matrix_nonzeros));
  }
}

TEST(SparseFisherPreconditioner, IsTheDampedHessianWhenItemsAreIndependentWithOneAttributeEach) {
  // Chains of length 1, one attribute an item, no START/END: H has no couplings M leaves out,
  // so M = 2 c2 I + kFisherWeight (H - 2 c2 I).
  DatasetBuilder builder;
  std::mt19937 rng(44);
  for (int s = 0; s < 60; ++s) {
    const std::string attribute = "a" + std::to_string(rng() % 5);
    const std::vector<NamedAttribute> item{{attribute, 0.5 + double(rng() % 3)}};
    builder.add_item(item, "y" + std::to_string(rng() % 3));
    builder.end_sequence();
  }
  const Dataset data = builder.finish();
  HessianAt at(data, make_features(true, false, false), 0.25, 45, 1.0);
  SparseFisherPreconditioner fisher(at.hessian);
  fisher.factorize();
  const auto v = without_disabled(random_weights(46, at.index.feature_count()), at.disabled);
  std::vector<double> hv(v.size()), mv(v.size());
  at.hessian.multiply(v, hv);
  fisher.multiply(v, mv);
  const double ridge = 2 * 0.25, weight = SparseFisherPreconditioner::kFisherWeight;
  for (std::size_t i = 0; i < at.index.state_count(); ++i)
    EXPECT_NEAR((mv[i] - ridge * v[i]) / weight, hv[i] - ridge * v[i], 1e-9) << i;
}

// f(x) = sum_i d_i (x_i - a_i)^2 with d from 1 to 1e4: Newton solves it in one step.
TEST(TrustRegionNewton, SolvesAnIllConditionedQuadraticInAFewIterations) {
  const std::size_t n = 40;
  std::vector<double> a(n), d(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = 3 * std::sin(double(i) + 1);
    d[i] = std::pow(1e4, double(i) / double(n - 1));
  }
  TrustRegionProblem problem;
  problem.objective = [&](std::span<const double> x, std::span<double> g) {
    double f = 0;
    for (std::size_t i = 0; i < n; ++i) {
      f += d[i] * (x[i] - a[i]) * (x[i] - a[i]);
      g[i] = 2 * d[i] * (x[i] - a[i]);
    }
    return f;
  };
  problem.set_point = [](std::span<const double>) {};
  problem.hessian_product = [&](std::span<const double> v, std::span<double> hv) {
    for (std::size_t i = 0; i < n; ++i) hv[i] = 2 * d[i] * v[i];
  };
  problem.precondition = [&](std::span<const double> r, std::span<double> z) {
    for (std::size_t i = 0; i < n; ++i) z[i] = r[i] / (2 * d[i]);
  };
  std::vector<double> x(n, 0.0);
  TrustRegionOptions options;
  options.delta = 0;
  options.epsilon = 1e-10;
  options.max_iterations = 50;
  const auto result = minimize_trust_region_newton(problem, x, options);
  EXPECT_EQ(result.stop_reason, "epsilon");
  EXPECT_LE(result.iterations, 3);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(x[i], a[i], 1e-8);
}

TEST(TrustRegionNewton, MinimisesRosenbrockThroughNegativeCurvature) {
  std::vector<double> at(2);
  TrustRegionProblem problem;
  problem.objective = testing::rosenbrock;
  problem.set_point = [&](std::span<const double> x) { at.assign(x.begin(), x.end()); };
  problem.hessian_product = [&](std::span<const double> v, std::span<double> hv) {
    const double h00 = 2 - 400 * (at[1] - 3 * at[0] * at[0]), h01 = -400 * at[0], h11 = 200;
    hv[0] = h00 * v[0] + h01 * v[1];
    hv[1] = h01 * v[0] + h11 * v[1];
  };
  std::vector<double> x{-1.2, 1.0};
  TrustRegionOptions options;
  options.delta = 0;
  options.epsilon = 1e-10;
  options.max_iterations = 200;
  const auto result = minimize_trust_region_newton(problem, x, options);
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_NEAR(x[1], 1.0, 1e-6);
  EXPECT_LT(result.iterations, 60);
}

TEST(NewtonTrainer, ReachesTheLbfgsOptimum) {
  const Dataset data = random_dataset(51, 80, 7, 12, 4, true);
  TrainerOptions options;
  options.c2 = 0.2;
  options.delta = 0;
  options.epsilon = 1e-8;
  options.max_iterations = 3000;
  TrainingReport lbfgs_report, newton_report;
  const Model lbfgs = train(data, all_sequences(data), options, nullptr, &lbfgs_report);
  options.algorithm = Algorithm::newton;
  const Model newton = train(data, all_sequences(data), options, nullptr, &newton_report);
  EXPECT_EQ(newton_report.algorithm, "newton");
  EXPECT_NEAR(newton_report.objective, lbfgs_report.objective, 1e-6 * lbfgs_report.objective);
  EXPECT_LE(newton_report.objective, lbfgs_report.objective * (1 + 1e-9));
  double largest = 0;
  for (std::size_t f = 0; f < lbfgs.weights().size(); ++f)
    largest = std::max(largest, std::abs(lbfgs.weights()[f] - newton.weights()[f]));
  EXPECT_LT(largest, 1e-4);
  // Newton's iterations are few and each is worth many L-BFGS ones.
  EXPECT_LT(newton_report.iterations, lbfgs_report.iterations);
  EXPECT_GT(newton_report.hessian_products, 0);
}

TEST(NewtonTrainer, PreconditionedAndPlainConjugateGradientsReachTheSameModel) {
  // The preconditioner changes the trust region's norm and the CG path, not the optimum.
  const Dataset data = random_dataset(52, 120, 8, 15, 5, true);
  TrainerOptions options;
  options.algorithm = Algorithm::newton;
  options.delta = 0;
  options.epsilon = 1e-7;
  TrainingReport with, without;
  const Model preconditioned = train(data, all_sequences(data), options, nullptr, &with);
  options.preconditioner = false;
  const Model plain = train(data, all_sequences(data), options, nullptr, &without);
  EXPECT_NEAR(with.objective, without.objective, 1e-9 * without.objective);
  for (std::size_t f = 0; f < plain.weights().size(); ++f)
    EXPECT_NEAR(preconditioned.weights()[f], plain.weights()[f], 1e-4) << f;
  EXPECT_GT(with.preconditioner_seconds, 0.0);
  EXPECT_EQ(without.preconditioner_seconds, 0.0);
}

TEST(NewtonTrainer, SameModelBytesForOneAndTwoThreads) {
  const Dataset data = random_dataset(53, 60, 8, 10, 4, true);
  TrainerOptions options;
  set_trainer_option(options, "algorithm", "newton");
  set_trainer_option(options, "feature.possible_transitions", "0");
  options.max_iterations = 6;
  const Model one = train(data, all_sequences(data), options);
  options.threads = 2;
  const Model two = train(data, all_sequences(data), options);
  ASSERT_EQ(one.weights().size(), two.weights().size());
  EXPECT_TRUE(testing::same_bytes(one.weights(), two.weights()));
}

TEST(NewtonTrainer, ResumesFromAPreviousModel) {
  const Dataset data = testing::random_dataset(54, 50, 6, 8, 3, false);
  TrainerOptions options;
  options.algorithm = Algorithm::newton;
  options.max_iterations = 2;
  TrainingReport first, resumed, fresh;
  const Model partial = train(data, all_sequences(data), options, nullptr, &first);
  options.max_iterations = 1;
  train(data, all_sequences(data), options, &partial, &resumed);
  train(data, all_sequences(data), options, nullptr, &fresh);
  EXPECT_LT(resumed.objective, fresh.objective);
  EXPECT_LE(resumed.objective, first.objective + 1e-9);
}

TEST(NewtonTrainer, OptionsNameItAndTheModelFileRecordsIt) {
  TrainerOptions o;
  set_trainer_option(o, "algorithm", "newton");
  set_trainer_option(o, "cg_tolerance", "0.05");
  set_trainer_option(o, "preconditioner", "none");
  EXPECT_EQ(o.algorithm, Algorithm::newton);
  EXPECT_EQ(o.cg_tolerance, 0.05);
  EXPECT_FALSE(o.preconditioner);
  EXPECT_THROW(set_trainer_option(o, "algorithm", "newtn"), std::invalid_argument);
  EXPECT_THROW(set_trainer_option(o, "preconditioner", "jacobi"), std::invalid_argument);
  EXPECT_THROW(set_trainer_option(o, "cg_tolerance", "1.5"), std::invalid_argument);
  const Dataset data = random_dataset(55, 10, 4, 5, 3, false);
  o.max_iterations = 2;
  TrainingReport report;
  train(data, all_sequences(data), o, nullptr, &report);
  const auto kv = report.key_values(o);
  auto value = [&](const std::string& key) {
    for (const auto& entry : kv)
      if (entry.key == key) return entry.value;
    return std::string("(missing)");
  };
  EXPECT_EQ(value("algorithm"), "newton");
  EXPECT_EQ(value("preconditioner"), "none");
  EXPECT_EQ(value("hessian_products"), std::to_string(report.hessian_products));
  set_trainer_option(o, "algorithm", "lbfgs");
  EXPECT_EQ(o.algorithm, Algorithm::lbfgs);
}

TEST(NewtonTrainer, RejectsL1BecauseNewtonNeedsASmoothObjective) {
  TrainerOptions o;
  set_trainer_option(o, "algorithm", "newton");
  EXPECT_THROW(set_trainer_option(o, "c1", "0.5"), std::invalid_argument);
  TrainerOptions p;
  set_trainer_option(p, "c1", "0.5");
  EXPECT_THROW(set_trainer_option(p, "algorithm", "newton"), std::invalid_argument);
  TrainerOptions direct;
  direct.algorithm = Algorithm::newton;
  direct.c1 = 1;
  const Dataset data = random_dataset(56, 5, 3, 4, 2, false);
  try {
    train(data, all_sequences(data), direct);
    FAIL() << "newton with c1 > 0 trained";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lbfgs"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace explica::crf
