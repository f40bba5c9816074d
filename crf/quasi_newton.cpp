#include "crf/quasi_newton.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace explica::crf {

double dot_product(std::span<const double> a, std::span<const double> b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

namespace {

double dot(std::span<const double> a, std::span<const double> b) { return dot_product(a, b); }

double l1_norm(std::span<const double> x) {
  double s = 0;
  for (const double v : x) s += std::abs(v);
  return s;
}

// OWL-QN's pseudo-gradient of f + c1 |x|_1.
void pseudo_gradient(std::span<const double> x, std::span<const double> g, double c1, std::span<double> pg) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] > 0) pg[i] = g[i] + c1;
    else if (x[i] < 0) pg[i] = g[i] - c1;
    else if (g[i] + c1 < 0) pg[i] = g[i] + c1;
    else if (g[i] - c1 > 0) pg[i] = g[i] - c1;
    else pg[i] = 0;
  }
}

}  // namespace

StoppingRules::StoppingRules(int period, double delta, double epsilon, int max_iterations, double initial_objective)
    : window_(std::max(1, period), initial_objective), delta_(delta), epsilon_(epsilon), max_iterations_(max_iterations) {}

std::string StoppingRules::after_iteration(IterationInfo& info, std::span<const double> x,
                                           const std::function<bool(const IterationInfo&)>& on_iteration) {
  const int k = info.iteration;
  const double f = info.objective;
  info.active = static_cast<std::size_t>(std::count_if(x.begin(), x.end(), [](double v) { return v != 0; }));
  const int period = static_cast<int>(window_.size());
  info.improvement = std::numeric_limits<double>::quiet_NaN();
  bool stop_delta = false;
  if (period <= k) {
    info.improvement = (window_[k % period] - f) / f;
    stop_delta = std::abs(info.improvement) < delta_;
  }
  window_[k % period] = f;
  info.x = x;
  if (on_iteration && !on_iteration(info)) return "callback";
  if (info.gradient_norm / std::max(1.0, std::sqrt(dot(x, x))) <= epsilon_) return "epsilon";
  if (stop_delta) return "delta";
  if (max_iterations_ > 0 && k >= max_iterations_) return "max_iterations";
  return {};
}

QuasiNewtonResult minimize_quasi_newton(const ObjectiveFunction& f, std::vector<double>& x,
                                        const QuasiNewtonOptions& options,
                                        const std::function<bool(const IterationInfo&)>& on_iteration) {
  const std::size_t n = x.size();
  const int m = std::max(1, options.memory);
  const bool l1 = options.c1 > 0;
  const double c1 = options.c1;
  std::vector<double> g(n), pg(l1 ? n : 0), d(n), x_new(n), g_new(n);
  std::vector<std::vector<double>> s_hist(m, std::vector<double>(n)), y_hist(m, std::vector<double>(n));
  std::vector<double> rho(m), alpha_coef(m);
  int stored = 0, newest = -1;
  QuasiNewtonResult result;

  auto full_objective = [&](std::span<const double> at, std::span<double> grad) {
    ++result.evaluations;
    double v = f(at, grad);
    if (l1) v += c1 * l1_norm(at);
    return v;
  };

  double fx = full_objective(x, g);
  std::span<const double> steer = g;  // the gradient the direction follows
  if (l1) {
    pseudo_gradient(x, g, c1, pg);
    steer = pg;
  }
  StoppingRules stopping(options.period, options.delta, options.epsilon, options.max_iterations, fx);
  auto norm_of = [](std::span<const double> v) { return std::sqrt(dot(v, v)); };
  if (norm_of(steer) / std::max(1.0, norm_of(x)) <= options.epsilon) {
    result.objective = fx;
    result.stop_reason = "epsilon";
    return result;
  }
  for (std::size_t i = 0; i < n; ++i) d[i] = -steer[i];
  double step = 1.0 / norm_of(d);

  for (int k = 1;; ++k) {
    if (l1)
      for (std::size_t i = 0; i < n; ++i)
        if (d[i] * pg[i] >= 0) d[i] = 0;  // keep the direction a descent direction of the orthant
    // Line search.
    const double slope = dot(steer, d);
    if (!(slope < 0)) {
      result.stop_reason = "line_search";
      break;
    }
    double f_new = 0;
    bool accepted = false;
    for (int trial = 0; trial < options.max_line_search; ++trial) {
      for (std::size_t i = 0; i < n; ++i) x_new[i] = x[i] + step * d[i];
      if (l1)
        for (std::size_t i = 0; i < n; ++i) {
          const double orthant = x[i] != 0 ? x[i] : -pg[i];
          if (x_new[i] * orthant <= 0) x_new[i] = 0;
        }
      f_new = full_objective(x_new, g_new);
      double decrease = 0;  // directional decrease along the (projected) step actually taken
      if (l1) {
        for (std::size_t i = 0; i < n; ++i) decrease += pg[i] * (x_new[i] - x[i]);
      } else {
        decrease = step * slope;
      }
      if (std::isfinite(f_new) && f_new <= fx + 1e-4 * decrease) {
        accepted = true;
        break;
      }
      double next = step * 0.5;
      if (!l1 && std::isfinite(f_new)) {
        // Minimiser of the quadratic through f(0), f'(0) and f(step), kept in [0.1, 0.5] * step.
        const double q = -slope * step * step / (2.0 * (f_new - fx - slope * step));
        next = std::clamp(q, 0.1 * step, 0.5 * step);
      }
      step = next;
    }
    if (!accepted) {
      result.stop_reason = "line_search";
      break;
    }
    // Curvature pair from the smooth gradient.
    newest = (newest + 1) % m;
    auto& s = s_hist[newest];
    auto& y = y_hist[newest];
    for (std::size_t i = 0; i < n; ++i) {
      s[i] = x_new[i] - x[i];
      y[i] = g_new[i] - g[i];
    }
    const double ys = dot(y, s), yy = dot(y, y);
    std::swap(x, x_new);
    std::swap(g, g_new);
    fx = f_new;
    result.iterations = k;
    result.objective = fx;
    if (l1) pseudo_gradient(x, g, c1, pg);
    steer = l1 ? std::span<const double>(pg) : std::span<const double>(g);

    IterationInfo info;
    info.iteration = k;
    info.objective = fx;
    info.gradient_norm = norm_of(steer);
    info.step = step;
    info.evaluations = result.evaluations;
    result.stop_reason = stopping.after_iteration(info, x, on_iteration);
    if (!result.stop_reason.empty()) break;

    if (ys > 1e-12 * std::max(1.0, yy)) {
      rho[newest] = 1.0 / ys;
      stored = std::min(stored + 1, m);
    } else {
      newest = (newest + m - 1) % m;  // drop the pair: it carries no curvature
    }
    // Two-loop recursion: d = -H * steer.
    for (std::size_t i = 0; i < n; ++i) d[i] = -steer[i];
    for (int c = 0, j = newest; c < stored; ++c, j = (j + m - 1) % m) {
      alpha_coef[j] = rho[j] * dot(s_hist[j], d);
      for (std::size_t i = 0; i < n; ++i) d[i] -= alpha_coef[j] * y_hist[j][i];
    }
    if (stored > 0) {
      const double gamma = 1.0 / (rho[newest] * dot(y_hist[newest], y_hist[newest]));
      for (std::size_t i = 0; i < n; ++i) d[i] *= gamma;
    }
    for (int c = 0, j = (newest + m - stored + 1) % m; c < stored; ++c, j = (j + 1) % m) {
      const double beta = rho[j] * dot(y_hist[j], d);
      for (std::size_t i = 0; i < n; ++i) d[i] += (alpha_coef[j] - beta) * s_hist[j][i];
    }
    step = 1.0;
  }
  result.objective = fx;
  return result;
}

}  // namespace explica::crf
