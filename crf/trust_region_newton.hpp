#pragma once
// Trust-region Newton minimisation (TRON: Lin, Weng & Keerthi 2008, "Trust region Newton method
// for large-scale logistic regression", JMLR 9, as implemented in LIBLINEAR's tron.cpp) for
// smooth, twice differentiable objectives offering f/gradient and Hessian-vector products.
//
// Each outer iteration solves the Newton system H s = -g approximately by Steihaug-Toint
// truncated conjugate gradients inside the trust region ||s||_M <= Delta: CG stops when the
// (preconditioned) residual is below cg_tolerance times its initial value, or when it leaves the
// region (then it stops on its boundary), or on negative curvature.  The step is accepted when
// the actual reduction is at least eta0 = 1e-4 times the predicted one, and Delta is updated
// with LIBLINEAR's rules (eta1 = 0.25, eta2 = 0.75; sigma1 = 0.25, sigma2 = 0.5, sigma3 = 4, with
// the step length alpha of the quadratic interpolation of f along s).  With a preconditioner
// the region is measured in M's norm, its products s'Ms, s'Md, d'Md carried by the CG
// recurrences (Conn, Gould & Toint, Trust-Region Methods, §7.5), so M is only ever solved with.
// Delta starts at sqrt(g' M^-1 g) (LIBLINEAR's ||g|| when M = I) and after the first trial step
// is cut to that step's length, as LIBLINEAR does.
//
// Stopping rules are those of L-BFGS (crf/quasi_newton.hpp), counted in accepted iterations:
// (f_{k-period} - f_k)/f_k < delta, ||g||/max(1, ||x||) < epsilon, max_iterations; besides,
// "trust_region" when the predicted reduction is not positive or both reductions fall below
// 1e-12 |f| (LIBLINEAR's warnings), i.e. nothing more can be gained in double precision.
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "crf/quasi_newton.hpp"

namespace explica::crf {

struct TrustRegionProblem {
  ObjectiveFunction objective;  // f(x) and its gradient
  // Called with the starting point and every accepted iterate, before the products at it
  // (may be empty when hessian_product needs no preparation).
  std::function<void(std::span<const double> x)> set_point;
  // hv = H(x) v at the last set_point.
  std::function<void(std::span<const double> v, std::span<double> hv)> hessian_product;
  // z = M^-1 r with M symmetric positive definite, at the last set_point; empty: M = I.
  std::function<void(std::span<const double> r, std::span<double> z)> precondition;
};

struct TrustRegionOptions {
  int max_iterations = 0;  // 0: no limit
  int period = 10;
  double delta = 1e-5;
  double epsilon = 1e-5;
  double cg_tolerance = 0.1;   // LIBLINEAR's eps_cg
  int max_cg_iterations = 0;   // per outer iteration; 0: the dimension
};

struct TrustRegionResult {
  int iterations = 0;         // accepted steps
  int evaluations = 0;        // objective evaluations (the start, every trial step)
  int hessian_products = 0;   // CG iterations in all
  int rejected_steps = 0;
  double objective = 0;
  std::string stop_reason;    // "delta", "epsilon", "max_iterations", "trust_region", "callback"
};

// Minimises from x (overwritten with the result).  on_iteration is called after every accepted
// step with the same IterationInfo as L-BFGS (step = ||s||, evaluations = objective evaluations);
// returning false stops.
TrustRegionResult minimize_trust_region_newton(const TrustRegionProblem& problem, std::vector<double>& x,
                                               const TrustRegionOptions& options,
                                               const std::function<bool(const IterationInfo&)>& on_iteration = {});

}  // namespace explica::crf
