#include "pipelines/reports/report_claims.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

#include "stages/evaluate/statistics.hpp"

namespace explica::pipelines {

std::string claims_markdown(const std::vector<Claim>& claims, const std::string& heading) {
  if (claims.empty()) return {};
  std::string md = "\n### " + heading + "\n\n";
  for (const auto& c : claims) {
    const char* verdict = !c.holds ? "not testable here" : *c.holds ? "holds here" : "does not hold here";
    md += fmt::format("- {} — **{}**: {}\n", c.statement, verdict, c.evidence);
  }
  return md;
}

WelchTest welch_t_test(std::span<const double> a, std::span<const double> b) {
  WelchTest r;
  const auto sa = stages::evaluate::summarize(a), sb = stages::evaluate::summarize(b);
  r.difference = sa.mean - sb.mean;
  if (sa.n < 2 || sb.n < 2) return r;
  const double va = sa.sd * sa.sd / double(sa.n), vb = sb.sd * sb.sd / double(sb.n);
  if (va + vb <= 0) {
    r.p_value = r.difference == 0 ? 1 : 0;
    return r;
  }
  r.t = r.difference / std::sqrt(va + vb);
  const double df = (va + vb) * (va + vb) / (va * va / double(sa.n - 1) + vb * vb / double(sb.n - 1));
  const boost::math::students_t distribution(df);
  r.p_value = 2 * boost::math::cdf(boost::math::complement(distribution, std::fabs(r.t)));
  return r;
}

double binomial_upper_p(std::size_t successes, std::size_t trials, double p0) {
  if (trials == 0 || successes == 0) return 1;
  const boost::math::binomial_distribution<double> distribution(double(trials), p0);
  return boost::math::cdf(boost::math::complement(distribution, double(successes - 1)));
}

std::string p_text(double p) { return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.4f}", p); }

std::string number_text(double v, int digits) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–"; }

std::string gnuplot_text(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\'') {
      out += "''";
    } else if (c == '_' || c == '^') {
      // A sub- or superscript of the whole word that follows: letters and digits.
      std::size_t j = i + 1;
      while (j < text.size() && std::isalnum(static_cast<unsigned char>(text[j]))) ++j;
      if (j == i + 1) {
        out += std::string("\\") + c;
      } else {
        out += std::string(1, c) + "{" + text.substr(i + 1, j - i - 1) + "}";
        i = j - 1;
      }
    } else if (c == '@' || c == '&' || c == '~' || c == '{' || c == '}') {
      out += std::string("\\") + c;
    } else {
      out += c;
    }
  }
  return out;
}

std::string yrange_covering(const std::vector<double>& low, const std::vector<double>& high, double floor,
                            double ceiling) {
  double lo = floor, hi = ceiling;
  for (double v : low)
    if (std::isfinite(v)) lo = std::min(lo, v);
  for (double v : high)
    if (std::isfinite(v)) hi = std::max(hi, v);
  const double margin = 0.05 * (hi - lo > 0 ? hi - lo : 1);
  return fmt::format("set yrange [{:.3f}:{:.3f}]", lo - margin, hi + margin);
}

}  // namespace explica::pipelines
