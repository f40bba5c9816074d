#pragma once
// A Newton-type trainer for the L2 CRF objective whose linear systems go through SuiteSparse.
//
// Each outer iteration solves H d = -g approximately by preconditioned conjugate gradients,
// where H v is the exact Hessian-vector product (a central difference of two gradients along
// v), and the preconditioner is a sparse approximation of the Fisher matrix: for every
// attribute, the label x label block of its state features (E[x x^T] restricted to one
// attribute), plus the transition block and 2*c2*I, assembled as one sparse SPD matrix and
// factored once per outer iteration by CHOLMOD.  A backtracking line search on the Newton
// direction keeps every step a decrease.  Stopping rules are the same as L-BFGS's.
#include <functional>
#include <string>
#include <vector>

#include "crf/chain_objective.hpp"
#include "crf/quasi_newton.hpp"

namespace explica::crf {

struct NewtonOptions {
  int max_iterations = 0;
  int period = 10;
  double delta = 1e-5;
  double epsilon = 1e-5;
  int max_cg_iterations = 30;
  double cg_tolerance = 0.1;  // relative residual at which CG stops (forcing term)
  bool precondition = true;   // false: plain CG (for comparison)
};

QuasiNewtonResult minimize_newton(ChainObjective& objective, std::vector<double>& w, const NewtonOptions& options,
                                  const std::function<bool(const IterationInfo&)>& on_iteration = {});

}  // namespace explica::crf
