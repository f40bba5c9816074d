#pragma once
// What every report kind shares: the paper's claims for its figure, each checked against this
// run's data ("holds here" / "does not hold here", the test and its p-value), the statistics
// those checks need beyond the paired t-test (Welch's t-test, the exact binomial test; Student's
// t and the binomial from Boost.Math), and text for gnuplot's enhanced mode.
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace explica::pipelines {

struct Claim {
  std::string statement;      // the paper's claim, in its words where short
  std::optional<bool> holds;  // nullopt: not testable on this run (too few data)
  std::string evidence;       // the numbers, the test and the p-value
};

// "### The paper's claims, checked on this run" (or another heading) and one line per claim.
std::string claims_markdown(const std::vector<Claim>& claims,
                            const std::string& heading = "The paper's claims, checked on this run");

// Two-sided Welch t-test of mean(a) = mean(b) (independent samples); p = 1 when undefined.
struct WelchTest {
  double difference = 0;  // mean(a) − mean(b)
  double t = 0;
  double p_value = 1;
};
WelchTest welch_t_test(std::span<const double> a, std::span<const double> b);

// One-sided exact binomial test: P(X >= successes) for X ~ Binomial(trials, p0).
double binomial_upper_p(std::size_t successes, std::size_t trials, double p0);

std::string p_text(double p);                    // "2.0e-09", "0.0312"
std::string number_text(double v, int digits = 3);  // "–" for NaN

// The text inside single quotes of a gnuplot command, enhanced mode: "θ_CRF" -> "θ_{CRF}" (a
// subscript of the whole word, not only its first letter), quotes doubled, '@', '&', '~', braces
// that the text did not mean as markup escaped.
std::string gnuplot_text(const std::string& text);

// A y range that shows every error bar: [min(low) − margin, max(high) + margin], widened to
// include [floor, ceiling] (e.g. 0 and 1 for θ), as gnuplot's "set yrange [a:b]".
std::string yrange_covering(const std::vector<double>& low, const std::vector<double>& high, double floor,
                            double ceiling);

}  // namespace explica::pipelines
