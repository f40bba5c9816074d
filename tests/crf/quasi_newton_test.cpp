// L-BFGS and OWL-QN on problems whose optimum is known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "crf/quasi_newton.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

// f(x) = sum_i d_i (x_i - a_i)^2, badly conditioned (d from 1 to 100).
struct Quadratic {
  std::vector<double> a, d;
  explicit Quadratic(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      a.push_back(std::sin(double(i) + 1.0) * 3.0);
      d.push_back(std::pow(100.0, double(i) / double(n - 1)));
    }
  }
  double operator()(std::span<const double> x, std::span<double> g) const {
    double f = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      f += d[i] * (x[i] - a[i]) * (x[i] - a[i]);
      g[i] = 2 * d[i] * (x[i] - a[i]);
    }
    return f;
  }
};

TEST(Lbfgs, FindsTheMinimumOfAQuadratic) {
  const Quadratic q(50);
  std::vector<double> x(50, 0.0);
  QuasiNewtonOptions options;
  options.delta = 0;        // stop on the gradient test only
  options.epsilon = 1e-9;
  options.max_iterations = 5000;
  const auto result = minimize_quasi_newton(q, x, options);
  EXPECT_NE(result.stop_reason, "max_iterations");
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], q.a[i], 1e-6);
  EXPECT_NEAR(result.objective, 0.0, 1e-9);
}

TEST(Lbfgs, MinimisesRosenbrock) {
  std::vector<double> x{-1.2, 1.0};
  QuasiNewtonOptions options;
  options.delta = 0;
  options.epsilon = 1e-9;
  options.max_iterations = 1000;
  minimize_quasi_newton(testing::rosenbrock, x, options);
  EXPECT_NEAR(x[0], 1.0, 1e-5);
  EXPECT_NEAR(x[1], 1.0, 1e-5);
}

TEST(OwlQn, SoftThresholdsASeparableQuadratic) {
  // argmin (x - a)^2 + c1 |x| = sign(a) max(|a| - c1/2, 0) per coordinate.
  Quadratic q(40);
  for (auto& d : q.d) d = 1.0;
  const double c1 = 2.0;
  std::vector<double> x(40, 0.0);
  QuasiNewtonOptions options;
  options.c1 = c1;
  options.delta = 0;
  options.epsilon = 1e-10;
  options.max_iterations = 500;
  const auto result = minimize_quasi_newton(q, x, options);
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double expected = std::copysign(std::max(std::abs(q.a[i]) - c1 / 2, 0.0), q.a[i]);
    EXPECT_NEAR(x[i], expected, 1e-6) << i;
    if (expected == 0) {
      EXPECT_EQ(x[i], 0.0) << "OWL-QN must produce exact zeros";
      ++zeros;
    }
  }
  EXPECT_GT(zeros, 5u);
  EXPECT_GT(result.iterations, 0);
}

TEST(Lbfgs, StopsOnRelativeImprovementOverTheWindow) {
  const Quadratic q(30);
  std::vector<double> x(30, 0.0);
  QuasiNewtonOptions options;
  options.epsilon = 0;
  options.delta = 1e-3;
  options.period = 3;
  int calls = 0;
  double last_improvement = 0;
  const auto result = minimize_quasi_newton(q, x, options, [&](const IterationInfo& info) {
    ++calls;
    last_improvement = info.improvement;
    return true;
  });
  if (result.stop_reason == "delta") {
    EXPECT_LT(std::abs(last_improvement), 1e-3);
  }
  EXPECT_EQ(calls, result.iterations);
}

TEST(Lbfgs, MaxIterationsIsHonoured) {
  const Quadratic q(30);
  std::vector<double> x(30, 0.0);
  QuasiNewtonOptions options;
  options.max_iterations = 4;
  options.delta = 0;
  options.epsilon = 0;
  const auto result = minimize_quasi_newton(q, x, options);
  EXPECT_EQ(result.iterations, 4);
  EXPECT_EQ(result.stop_reason, "max_iterations");
}

}  // namespace
}  // namespace explica::crf
