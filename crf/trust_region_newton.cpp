#include "crf/trust_region_newton.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace explica::crf {
namespace {

double dot(std::span<const double> a, std::span<const double> b) { return dot_product(a, b); }

// y += alpha * x
void axpy(double alpha, std::span<const double> x, std::span<double> y) {
  for (std::size_t i = 0; i < x.size(); ++i) y[i] += alpha * x[i];
}

struct CgOutcome {
  int iterations = 0;
  bool reached_boundary = false;
  double step_norm = 0;  // ||s||_M
};

// Steihaug-Toint preconditioned CG on H s = -g within ||s||_M <= radius.  Leaves s and the
// residual r = -g - H s.
class TruncatedCg {
 public:
  TruncatedCg(const TrustRegionProblem& problem, std::size_t n) : problem_(problem), z_(n), d_(n), hd_(n) {}

  void precondition(std::span<const double> r, std::span<double> z) const {
    if (problem_.precondition) problem_.precondition(r, z);
    else std::copy(r.begin(), r.end(), z.begin());
  }

  CgOutcome solve(std::span<const double> g, double radius, double tolerance, int max_iterations,
                  std::span<double> s, std::span<double> r) {
    CgOutcome out;
    std::fill(s.begin(), s.end(), 0.0);
    for (std::size_t i = 0; i < g.size(); ++i) r[i] = -g[i];
    precondition(r, z_);
    std::copy(z_.begin(), z_.end(), d_.begin());
    double rz = dot(r, z_);
    const double stop = tolerance * std::sqrt(rz);
    double sms = 0, smd = 0, dmd = rz;  // s'Ms, s'Md, d'Md
    const double radius2 = radius * radius;
    while (out.iterations < max_iterations && std::sqrt(rz) > stop) {
      ++out.iterations;
      problem_.hessian_product(d_, hd_);
      const double dhd = dot(d_, hd_);
      const double alpha = rz / dhd;
      const double sms_next = sms + 2 * alpha * smd + alpha * alpha * dmd;
      if (!(dhd > 0) || sms_next > radius2) {
        // To the boundary along d: the tau >= 0 with ||s + tau d||_M = radius (stable roots).
        const double room = std::max(0.0, radius2 - sms);
        const double rad = std::sqrt(smd * smd + dmd * room);
        const double tau = smd >= 0 ? room / (smd + rad) : (rad - smd) / dmd;
        axpy(tau, d_, s);
        axpy(-tau, hd_, r);
        sms += 2 * tau * smd + tau * tau * dmd;
        out.reached_boundary = true;
        break;
      }
      axpy(alpha, d_, s);
      axpy(-alpha, hd_, r);
      sms = sms_next;
      precondition(r, z_);
      const double rz_next = dot(r, z_);
      const double beta = rz_next / rz;
      smd = beta * (smd + alpha * dmd);
      dmd = rz_next + beta * beta * dmd;
      for (std::size_t i = 0; i < d_.size(); ++i) d_[i] = z_[i] + beta * d_[i];
      rz = rz_next;
    }
    out.step_norm = std::sqrt(std::max(0.0, sms));
    return out;
  }

 private:
  const TrustRegionProblem& problem_;
  std::vector<double> z_, d_, hd_;
};

}  // namespace

TrustRegionResult minimize_trust_region_newton(const TrustRegionProblem& problem, std::vector<double>& x,
                                               const TrustRegionOptions& options,
                                               const std::function<bool(const IterationInfo&)>& on_iteration) {
  // LIBLINEAR's constants.
  constexpr double eta0 = 1e-4, eta1 = 0.25, eta2 = 0.75;
  constexpr double sigma1 = 0.25, sigma2 = 0.5, sigma3 = 4;
  const std::size_t n = x.size();
  std::vector<double> g(n), s(n), r(n), x_new(n), g_new(n);
  TrustRegionResult result;
  TruncatedCg cg(problem, n);
  const int max_cg = options.max_cg_iterations > 0 ? options.max_cg_iterations
                                                   : static_cast<int>(std::min<std::size_t>(n, 1u << 30));
  auto norm_of = [](std::span<const double> v) { return std::sqrt(dot(v, v)); };

  double f = problem.objective(x, g);
  ++result.evaluations;
  result.objective = f;
  if (norm_of(g) / std::max(1.0, norm_of(x)) <= options.epsilon) {
    result.stop_reason = "epsilon";
    return result;
  }
  if (problem.set_point) problem.set_point(x);
  cg.precondition(g, s);  // s as scratch: M^-1 g
  double radius = std::sqrt(std::max(0.0, dot(g, s)));
  bool first_trial = true;
  StoppingRules stopping(options.period, options.delta, options.epsilon, options.max_iterations, f);

  for (;;) {
    const CgOutcome step = cg.solve(g, radius, options.cg_tolerance, max_cg, s, r);
    result.hessian_products += step.iterations;
    for (std::size_t i = 0; i < n; ++i) x_new[i] = x[i] + s[i];
    const double gs = dot(g, s);
    const double predicted = -0.5 * (gs - dot(s, r));  // -(g's + s'Hs/2)
    const double f_new = problem.objective(x_new, g_new);
    ++result.evaluations;
    const double actual = std::isfinite(f_new) ? f - f_new : -std::numeric_limits<double>::infinity();
    if (first_trial) radius = std::min(radius, step.step_norm);
    first_trial = false;
    // Minimiser of the quadratic through f, g's and f_new along s, as a multiple of s.
    const double curvature = f_new - f - gs;
    const double alpha = !std::isfinite(f_new) ? sigma1 : curvature <= 0 ? sigma3 : std::max(sigma1, -0.5 * gs / curvature);
    const double step_norm = step.step_norm;
    if (actual < eta0 * predicted) radius = std::min(alpha * step_norm, sigma2 * radius);
    else if (actual < eta1 * predicted) radius = std::max(sigma1 * radius, std::min(alpha * step_norm, sigma2 * radius));
    else if (actual < eta2 * predicted) radius = std::max(sigma1 * radius, std::min(alpha * step_norm, sigma3 * radius));
    else if (step.reached_boundary) radius = sigma3 * radius;
    else radius = std::max(radius, std::min(alpha * step_norm, sigma3 * radius));

    if (actual > eta0 * predicted) {
      std::swap(x, x_new);
      std::swap(g, g_new);
      f = f_new;
      IterationInfo info;
      info.iteration = ++result.iterations;
      info.objective = f;
      info.gradient_norm = norm_of(g);
      info.step = norm_of(s);
      info.evaluations = result.evaluations;
      result.objective = f;
      result.stop_reason = stopping.after_iteration(info, x, on_iteration);
      if (!result.stop_reason.empty()) break;
      if (problem.set_point) problem.set_point(x);
    } else {
      ++result.rejected_steps;
    }
    if (!(predicted > 0) || (std::abs(actual) <= 1e-12 * std::abs(f) && std::abs(predicted) <= 1e-12 * std::abs(f))) {
      result.stop_reason = "trust_region";
      break;
    }
  }
  return result;
}

}  // namespace explica::crf
