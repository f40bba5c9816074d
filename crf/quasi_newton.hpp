#pragma once
// Limited-memory quasi-Newton minimisation: L-BFGS for smooth objectives and OWL-QN (Andrew &
// Gao 2007) for smooth + c1 * ||x||_1.  Stopping rules are CRFsuite's (liblbfgs'):
//   - relative improvement over a window: (f_{k-period} - f_k) / f_k < delta,
//   - gradient test: ||g|| / max(1, ||x||) < epsilon (pseudo-gradient for OWL-QN),
//   - max_iterations.
// The line search backtracks from step 1 (1/||g|| on the first iteration) until the Armijo
// condition holds, with a safeguarded quadratic interpolation; the CRF objective is convex, so
// s'y > 0 holds for the accepted steps and no Wolfe curvature test is needed.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace explica::crf {

// Returns f(x) and writes grad f(x).
using ObjectiveFunction = std::function<double(std::span<const double> x, std::span<double> gradient)>;

struct QuasiNewtonOptions {
  int memory = 6;
  double c1 = 0;              // > 0: OWL-QN with this L1 weight (all coordinates)
  int max_iterations = 0;     // 0: no limit
  int period = 10;
  double delta = 1e-5;
  double epsilon = 1e-5;
  int max_line_search = 20;
};

struct IterationInfo {
  int iteration = 0;
  double objective = 0;       // including the L1 term
  double improvement = 0;     // relative improvement over the window (NaN before it fills)
  double gradient_norm = 0;
  double step = 0;
  int evaluations = 0;        // objective evaluations so far
  std::size_t active = 0;     // non-zero coordinates
  std::span<const double> x;  // the iterate (valid during the on_iteration call)
};

struct QuasiNewtonResult {
  int iterations = 0;
  int evaluations = 0;
  double objective = 0;
  std::string stop_reason;  // "delta", "epsilon", "max_iterations", "line_search", "callback"
};

// a . b, in index order (the optimisers' one inner product, so their sums round alike).
double dot_product(std::span<const double> a, std::span<const double> b);

// CRFsuite's stopping rules as L-BFGS applies them after an accepted iteration (shared with the
// trust-region Newton trainer, crf/trust_region_newton.hpp).  after_iteration takes info with
// iteration, objective, gradient_norm, step and evaluations filled in, adds improvement and
// active, calls on_iteration, and returns why to stop ("callback", "epsilon", "delta",
// "max_iterations", tested in that order) or an empty string to go on.
class StoppingRules {
 public:
  StoppingRules(int period, double delta, double epsilon, int max_iterations, double initial_objective);
  std::string after_iteration(IterationInfo& info, std::span<const double> x,
                              const std::function<bool(const IterationInfo&)>& on_iteration);

 private:
  std::vector<double> window_;
  double delta_, epsilon_;
  int max_iterations_;
};

// Minimises from x (overwritten with the result).  `on_iteration` returning false stops.
QuasiNewtonResult minimize_quasi_newton(const ObjectiveFunction& f, std::vector<double>& x,
                                        const QuasiNewtonOptions& options,
                                        const std::function<bool(const IterationInfo&)>& on_iteration = {});

}  // namespace explica::crf
