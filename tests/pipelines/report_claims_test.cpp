// What the reports share (pipelines/reports/report_claims.hpp, report_html.cpp): the statistics
// behind each claim line, gnuplot's enhanced text, and the HTML page with its figures inlined.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "pipelines/reports/report_claims.hpp"
#include "pipelines/reports/report_kinds.hpp"

namespace explica::pipelines {
namespace {

TEST(ReportClaims, WelchTestMatchesAKnownValue) {
  // Means 3 and 5, variances 2.5 each: t = -2, df = 8, two-sided p = 0.0805 (R: t.test(a, b)).
  const std::vector<double> a = {1, 2, 3, 4, 5}, b = {3, 4, 5, 6, 7};
  const auto w = welch_t_test(a, b);
  EXPECT_NEAR(w.difference, -2.0, 1e-12);
  EXPECT_NEAR(w.t, -2.0 / std::sqrt(1.0), 1e-9);  // sd² = 2.5 each: sqrt(2.5/5 + 2.5/5) = 1
  EXPECT_NEAR(w.p_value, 0.0805, 5e-4);           // t = -2, df = 8
  EXPECT_DOUBLE_EQ(welch_t_test(std::vector<double>{1}, b).p_value, 1.0) << "undefined with one value";
}

TEST(ReportClaims, ExactBinomialTail) {
  EXPECT_NEAR(binomial_upper_p(10, 10, 0.5), std::pow(0.5, 10), 1e-15);
  EXPECT_NEAR(binomial_upper_p(9, 10, 0.5), 11 * std::pow(0.5, 10), 1e-15);
  EXPECT_DOUBLE_EQ(binomial_upper_p(0, 10, 0.5), 1.0);
}

TEST(ReportClaims, ClaimLinesSayWhetherEachHolds) {
  const std::string md = claims_markdown({{"alike at level 1", false, "gap 0.076, p = 2.0e-09"},
                                          {"between the bounds", true, "p = 0.0010"},
                                          {"too few", std::nullopt, "one set"}});
  EXPECT_NE(md.find("- alike at level 1 — **does not hold here**: gap 0.076, p = 2.0e-09"), std::string::npos) << md;
  EXPECT_NE(md.find("**holds here**"), std::string::npos);
  EXPECT_NE(md.find("**not testable here**"), std::string::npos);
}

TEST(ReportClaims, GnuplotSubscriptsTheWholeWord) {
  EXPECT_EQ(gnuplot_text("θ_CRF/θ* and β_CRF/β*"), "θ_{CRF}/θ* and β_{CRF}/β*");
  EXPECT_EQ(gnuplot_text("Fig. 3's ratio"), "Fig. 3''s ratio");
  EXPECT_EQ(gnuplot_text("a_ b @c"), "a\\_ b \\@c");
}

TEST(ReportClaims, YRangeCoversEveryErrorBar) {
  EXPECT_EQ(yrange_covering({0.2, -0.1}, {1.3, 0.9}, 0, 1), "set yrange [-0.170:1.370]");
  EXPECT_EQ(yrange_covering({NAN}, {NAN}, 0, 1), "set yrange [-0.050:1.050]");
}

TEST(ReportHtml, TablesListsAndInlineFigures) {
  const auto dir = std::filesystem::temp_directory_path() / ("explica-report-html-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "report");
  std::ofstream(dir / "report" / "fig.svg") << "<?xml version=\"1.0\"?>\n<svg width=\"10\"><text>plot</text></svg>\n";
  const std::string md =
      "# fig4\n\nSome **bold** and `code` text\non two lines.\n\n| by | p |\n|---|---|\n| theta | 0.001 |\n\n"
      "![Fig](report/fig.png)  ([SVG](report/fig.svg))\n\n![Gone](report/gone.png)  ([SVG](report/gone.svg))\n\n"
      "- a claim — **holds here**: p < 0.05\n";
  const std::string html = markdown_page_to_html(md, dir, "fig4");
  std::filesystem::remove_all(dir);
  EXPECT_NE(html.find("<h1>fig4</h1>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>Some <strong>bold</strong> and <code>code</code> text on two lines.</p>"), std::string::npos)
      << html;
  EXPECT_NE(html.find("<tr><th>by</th><th>p</th></tr>"), std::string::npos) << html;
  EXPECT_NE(html.find("<tr><td>theta</td><td>0.001</td></tr>"), std::string::npos) << html;
  EXPECT_NE(html.find("<svg width=\"10\"><text>plot</text></svg>"), std::string::npos) << "the SVG is inlined";
  EXPECT_EQ(html.find("<?xml"), std::string::npos) << "without its XML prolog";
  EXPECT_NE(html.find("report/gone.svg not drawn"), std::string::npos) << "a missing figure is said to be missing";
  EXPECT_NE(html.find("<li>a claim — <strong>holds here</strong>: p &lt; 0.05</li>"), std::string::npos) << html;
}

}  // namespace
}  // namespace explica::pipelines
