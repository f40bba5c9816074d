#include "stages/evaluate/statistics.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace explica::stages::evaluate {

Summary summarize(std::span<const double> values) {
  Summary s;
  s.n = values.size();
  if (s.n == 0) return s;
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / double(s.n);
  if (s.n < 2) return s;
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(squares / double(s.n - 1));
  return s;
}

PairedTTest paired_t_test(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) throw std::invalid_argument("paired t-test on samples of different sizes");
  PairedTTest r;
  r.n = a.size();
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const Summary s = summarize(d);
  r.mean_difference = s.mean;
  if (r.n < 2) return r;
  if (s.sd == 0) {
    r.p_value = s.mean == 0 ? 1.0 : 0.0;
    r.t = s.mean == 0 ? 0 : std::copysign(INFINITY, s.mean);
    return r;
  }
  r.t = s.mean / (s.sd / std::sqrt(double(r.n)));
  const boost::math::students_t distribution(double(r.n - 1));
  r.p_value = 2 * boost::math::cdf(boost::math::complement(distribution, std::fabs(r.t)));
  return r;
}

}  // namespace explica::stages::evaluate
