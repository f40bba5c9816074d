// Reports on how well predicted θ, β match the ground truth: summary and Fig. 3, each with the
// paper's claims checked on this run's data (pipelines/reports/report_claims.hpp).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/reports/report_claims.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/evaluate/statistics.hpp"

namespace explica::pipelines {
namespace {

using stages::evaluate::paired_t_test;
using stages::evaluate::summarize;

struct PredictionSample {
  std::vector<std::string> plan_id;
  std::vector<double> theta, theta_true, beta, beta_true, length;
  std::vector<double> theta_ratio, beta_ratio;  // only where the truth is > 0
  std::size_t plans = 0;
};

PredictionSample read_sample(const std::filesystem::path& path) {
  PredictionSample s;
  formats::RecordFileSource<formats::Score> source(path);
  formats::Score score;
  while (source.next(score)) {
    ++s.plans;
    s.plan_id.push_back(score.plan_id);
    s.theta.push_back(score.theta);
    s.beta.push_back(score.beta);
    s.theta_true.push_back(score.theta_true);
    s.beta_true.push_back(score.beta_true);
    s.length.push_back(double(score.plan_length));
    // Decision: a ratio is undefined where the ground truth is 0; such plans are counted, not averaged.
    if (score.theta_true > 0) s.theta_ratio.push_back(score.theta / score.theta_true);
    if (score.beta_true > 0) s.beta_ratio.push_back(score.beta / score.beta_true);
  }
  return s;
}

std::vector<double> deviations_from_one(const std::vector<double>& ratios) {
  std::vector<double> out;
  for (double r : ratios) out.push_back(std::fabs(r - 1));
  return out;
}

double mean_of(const std::vector<double>& v) { return v.empty() ? NAN : summarize(v).mean; }

std::size_t within(const std::vector<double>& ratios, double low, double high) {
  return std::size_t(std::count_if(ratios.begin(), ratios.end(), [&](double r) { return r >= low && r <= high; }));
}

bool is_identity(const PredictionSample& s) {
  if (s.plans == 0) return false;
  for (std::size_t i = 0; i < s.plans; ++i)
    if (std::fabs(s.theta[i] - s.theta_true[i]) > 1e-12 || std::fabs(s.beta[i] - s.beta_true[i]) > 1e-12) return false;
  return true;
}

// Why predicted = truth when it is, so a reader does not take it for a result.
const char* kIdentityNote =
    "Predicted = ground truth on every plan: an identity, not a finding. The plans were labeled by the exact labeler "
    "(rover-oracle), whose rule the \"ours\" feature templates compute themselves (optimal_progress: whether the "
    "action shortens the optimal plan to G; targets: the closest target and the next one), so the CRF only has to copy "
    "two features into the label. Label with a panel of simulated annotators (labeler = \"panel\") for an experiment "
    "that can fail.";

bool numeric(const std::string& text) {
  if (text.empty()) return false;
  char* end = nullptr;
  std::strtod(text.c_str(), &end);
  return end && *end == '\0';
}

// Mean abs error of predicted θ and of β against the truth, over the sample's plans.
std::pair<double, double> mean_abs_errors(const PredictionSample& s) {
  double theta_mae = 0, beta_mae = 0;
  for (std::size_t i = 0; i < s.plans; ++i) {
    theta_mae += std::fabs(s.theta[i] - s.theta_true[i]) / double(s.plans);
    beta_mae += std::fabs(s.beta[i] - s.beta_true[i]) / double(s.plans);
  }
  return {theta_mae, beta_mae};
}

// The ratio report's table: its CSV, its Markdown rows and what the plot and the claims read.
struct RatioTable {
  static constexpr const char* kHeader =
      "series,level,plans,theta_ratio_mean,theta_ratio_sd,beta_ratio_mean,beta_ratio_sd,theta_mean_abs_ratio_error,"
      "beta_mean_abs_ratio_error,theta_mae,beta_mae,theta_undefined,beta_undefined\n";
  std::string csv = kHeader, md;
  std::map<std::string, std::string> series_data;                                       // series -> CSV rows
  std::map<std::string, std::vector<std::pair<std::string, PredictionSample>>> samples;  // series -> (level, sample)
  bool all_numeric = true, identity = false;
  std::vector<double> low, high;  // the error bars' ends, for the y range
};

RatioTable ratio_table(const ReportContext& c) {
  RatioTable t;
  for (const auto& [label, step] : c.report.inputs) {
    const auto slash = label.find('/');
    const std::string series = slash == std::string::npos ? "model" : label.substr(0, slash);
    const std::string level = slash == std::string::npos ? label : label.substr(slash + 1);
    t.all_numeric = t.all_numeric && numeric(level);
    PredictionSample s = read_sample(c.input_path(step));
    t.identity = t.identity || is_identity(s);
    const auto tr = summarize(s.theta_ratio), br = summarize(s.beta_ratio);
    t.low.insert(t.low.end(), {tr.mean - tr.sd, br.mean - br.sd});
    t.high.insert(t.high.end(), {tr.mean + tr.sd, br.mean + br.sd});
    const auto [theta_mae, beta_mae] = mean_abs_errors(s);
    const double tdev = mean_of(deviations_from_one(s.theta_ratio)), bdev = mean_of(deviations_from_one(s.beta_ratio));
    const std::string row = fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", series, level, s.plans, tr.mean,
                                        tr.sd, br.mean, br.sd, tdev, bdev, theta_mae, beta_mae,
                                        s.plans - s.theta_ratio.size(), s.plans - s.beta_ratio.size());
    t.csv += row;
    t.series_data[series] += row;
    t.md += fmt::format("| {} | {} | {} | {} ± {} | {} | {} ± {} | {} | {} | {} | {}/{} |\n", series, level, s.plans,
                        number_text(tr.mean), number_text(tr.sd), number_text(tdev), number_text(br.mean),
                        number_text(br.sd), number_text(bdev), number_text(theta_mae), number_text(beta_mae),
                        s.plans - s.theta_ratio.size(), s.plans - s.beta_ratio.size());
    t.samples[series].emplace_back(level, std::move(s));
  }
  return t;
}

const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};

// The plot of numeric levels: ratio per level (θ and β of each feature set, each its own colour
// and marker, shifted apart so no error bar hides another); writes each series' CSV.
std::string ratio_per_level_plot(const ReportContext& c, const RatioTable& t) {
  double min_level = 1e300, max_level = -1e300;
  for (const auto& [series, levels] : t.samples)
    for (const auto& [level, s] : levels) min_level = std::min(min_level, std::stod(level)),
                                          max_level = std::max(max_level, std::stod(level));
  const std::size_t count = t.samples.begin()->second.size();
  const double step = count > 1 ? (max_level - min_level) / double(count - 1) : 1;
  const double shift = 0.06 * step;
  std::string plot_body = fmt::format("set title '{}'\nset xlabel '{}'\nset ylabel 'predicted / ground truth'\n{}\n"
                                      "set xrange [{}:{}]\nplot ",
                                      gnuplot_text(c.report.title),
                                      gnuplot_text(c.report.options.value("x_label", "maximum number of hidden goals")),
                                      yrange_covering(t.low, t.high, 0, 1.5), min_level - 0.5 * step, max_level + 0.5 * step);
  int k = 0;
  std::size_t colour = 0;
  const double n_curves = 2.0 * double(t.series_data.size());
  for (const auto& [series, rows] : t.series_data) {
    const std::string data = c.report.id + "-" + series + ".csv";
    c.write_csv(data, RatioTable::kHeader + rows);
    for (int measure = 0; measure < 2; ++measure, ++k) {
      const double dx = (double(k) - (n_curves - 1) / 2) * shift;
      plot_body += fmt::format("{}'{}' using ($2{:+.3f}):{}:{} with yerrorlines lw 2 pt {} ps 1.2 dt {} lc rgb '{}' "
                               "title '{} ratio ({})'",
                               k ? ", " : "", data, dx, measure ? 6 : 4, measure ? 7 : 5, measure ? (k < 2 ? 5 : 4) : (k < 2 ? 7 : 6),
                               measure ? 2 : 1, kColours[colour++ % 6], measure ? "β" : "θ", series);
    }
  }
  return plot_body + ", 1 with lines lc 'black' dt 3 notitle";
}

// The plot of one mixed test set: one point per plan, predicted against ground truth (on the
// diagonal when exact); writes the plans' CSV.
std::string predicted_against_truth_plot(const ReportContext& c, const RatioTable& t) {
  std::string rows = "series,level,plan,theta,theta_true,beta,beta_true\n";
  for (const auto& [series, levels] : t.samples)
    for (const auto& [level, s] : levels)
      for (std::size_t i = 0; i < s.plans; ++i)
        rows += fmt::format("{},{},{},{},{},{},{}\n", series, level, s.plan_id[i], s.theta[i], s.theta_true[i],
                            s.beta[i], s.beta_true[i]);
  const std::string data = c.report.id + "-plans.csv";
  c.write_csv(data, rows);
  return fmt::format("set title '{}'\nset xlabel 'ground truth (panel mean)'\nset ylabel 'predicted'\n"
                     "set xrange [-0.05:1.05]\nset yrange [-0.05:1.05]\nset size ratio -1\n"
                     "plot '{}' using 5:4 with points pt 7 ps 0.8 lc rgb '{}' title 'θ', "
                     "'{}' using 7:6 with points pt 4 ps 0.8 lc rgb '{}' title 'β', "
                     "x with lines lc 'black' dt 3 title 'predicted = truth'",
                     gnuplot_text(c.report.title), data, kColours[0], data, kColours[1]);
}

using LevelSamples = std::vector<std::pair<std::string, PredictionSample>>;

// The paper's claims for Fig. 3 (Sec. V.A.2.a) on one feature set: ratios generally within
// 50-150 %, and (numeric levels) the oscillation level not influencing the prediction much.
void add_fig3_claims(std::vector<Claim>& claims, const std::string& series, const LevelSamples& levels,
                     bool all_numeric) {
  double worst_share = 2;
  std::string worst_where;
  std::size_t worst_in = 0, worst_n = 0;
  for (const auto& [level, s] : levels)
    for (int measure = 0; measure < 2; ++measure) {
      const auto& ratios = measure ? s.beta_ratio : s.theta_ratio;
      if (ratios.empty()) continue;
      const std::size_t in = within(ratios, 0.5, 1.5);
      const double share = double(in) / double(ratios.size());
      if (share < worst_share) worst_share = share, worst_in = in, worst_n = ratios.size(),
                               worst_where = fmt::format("{} at level {}", measure ? "β" : "θ", level);
    }
  if (worst_n == 0) return;
  const double p = binomial_upper_p(worst_in, worst_n, 0.5);
  claims.push_back({fmt::format("Fig. 3 ({} features): the ratios are generally between 50 % and 150 %", series),
                    worst_share > 0.5 && p < 0.05,
                    fmt::format("lowest share of plans within 50–150 %: {:.1f} % ({} of {}, {}); exact binomial test "
                                "of share > 50 %: p = {}",
                                100 * worst_share, worst_in, worst_n, worst_where, p_text(p))});
  if (levels.size() < 2 || !all_numeric) return;
  const auto& first = levels.front().second;
  const auto& last = levels.back().second;
  const auto wt = welch_t_test(deviations_from_one(last.theta_ratio), deviations_from_one(first.theta_ratio));
  const auto wb = welch_t_test(deviations_from_one(last.beta_ratio), deviations_from_one(first.beta_ratio));
  // "Much": a significant change (5 %) of more than 0.05 in mean abs(ratio − 1).
  const bool holds = !((wt.p_value < 0.05 && std::fabs(wt.difference) > 0.05) ||
                       (wb.p_value < 0.05 && std::fabs(wb.difference) > 0.05));
  claims.push_back(
      {fmt::format("Fig. 3 ({} features): the oscillation level does not influence the prediction much", series), holds,
       fmt::format("mean abs(ratio − 1) at level {} minus level {}: θ {:+.3f} (Welch t-test p = {}), β {:+.3f} "
                   "(p = {}); counted as \"much\" when significant at 5 % and above 0.05",
                   levels.back().first, levels.front().first, wt.difference, p_text(wt.p_value), wb.difference,
                   p_text(wb.p_value))});
}

// The project's own goal for its features (fig3.toml): mean abs(ratio − 1) ≤ 0.05 at every level.
void add_own_features_goal(std::vector<Claim>& claims, const LevelSamples& ours) {
  double worst = 0;
  std::string where;
  for (const auto& [level, s] : ours)
    for (int measure = 0; measure < 2; ++measure) {
      const double dev = mean_of(deviations_from_one(measure ? s.beta_ratio : s.theta_ratio));
      if (dev > worst) worst = dev, where = fmt::format("{} at level {}", measure ? "β" : "θ", level);
    }
  claims.push_back({"Our goal: mean abs(ratio − 1) ≤ 0.05 at every level with our features", worst <= 0.05,
                    fmt::format("largest {:.3f} ({}; a threshold, no test)", worst, where)});
}

// Ours against the paper's features on the same plans: paired by plan, abs error of θ and β.
void add_features_comparison(std::vector<Claim>& claims, const LevelSamples& ours, const LevelSamples& paper) {
  std::vector<double> ours_err, paper_err;
  for (const auto& [level, o] : ours)
    for (const auto& [plevel, p] : paper) {
      if (plevel != level) continue;
      std::map<std::string, std::size_t> index;
      for (std::size_t i = 0; i < p.plans; ++i) index[p.plan_id[i]] = i;
      for (std::size_t i = 0; i < o.plans; ++i) {
        const auto it = index.find(o.plan_id[i]);
        if (it == index.end()) continue;
        ours_err.push_back(std::fabs(o.theta[i] - o.theta_true[i]) + std::fabs(o.beta[i] - o.beta_true[i]));
        paper_err.push_back(std::fabs(p.theta[it->second] - p.theta_true[it->second]) +
                            std::fabs(p.beta[it->second] - p.beta_true[it->second]));
      }
    }
  const auto t = paired_t_test(paper_err, ours_err);
  claims.push_back({"Beyond the paper: our features predict θ and β better than the paper's",
                    t.n >= 2 ? std::optional<bool>(t.mean_difference > 0 && t.p_value < 0.05) : std::nullopt,
                    fmt::format("mean abs error |θ − θ*| + |β − β*| per plan: paper {:.3f}, ours {:.3f} over {} plans; "
                                "paired t-test p = {}",
                                mean_of(paper_err), mean_of(ours_err), t.n, p_text(t.p_value))});
}

}  // namespace

std::string write_summary_report(const ReportContext& c) {
  std::string csv = "input,plans,theta_mean,theta_true_mean,beta_mean,beta_true_mean,theta_mae,beta_mae,plan_length_mean\n";
  std::string md =
      "| input | plans | θ predicted | θ* | β predicted | β* | θ MAE | β MAE | plan length |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  bool identity = false;
  for (const auto& [label, step] : c.report.inputs) {
    const PredictionSample s = read_sample(c.input_path(step));
    const auto t = summarize(s.theta), tt = summarize(s.theta_true), b = summarize(s.beta), bt = summarize(s.beta_true),
               l = summarize(s.length);
    const auto [theta_mae, beta_mae] = mean_abs_errors(s);
    identity = identity || is_identity(s);
    csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", label, s.plans, t.mean, tt.mean, b.mean, bt.mean, theta_mae,
                       beta_mae, l.mean);
    md += fmt::format("| {} | {} | {} ± {} | {} ± {} | {} ± {} | {} ± {} | {} | {} | {} |\n", label, s.plans,
                      number_text(t.mean), number_text(t.sd), number_text(tt.mean), number_text(tt.sd),
                      number_text(b.mean), number_text(b.sd), number_text(bt.mean), number_text(bt.sd),
                      number_text(theta_mae), number_text(beta_mae), number_text(l.mean, 1));
  }
  c.write_csv(c.report.id + ".csv", csv);
  if (identity) md += std::string("\n") + kIdentityNote + "\n";
  return md;
}

// Sections: the table (ratio_table), the identity note, the plot, the claims.
std::string write_prediction_ratio_report(const ReportContext& c) {
  RatioTable t = ratio_table(c);
  std::string md =
      "θ_CRF/θ* and β_CRF/β* per plan, mean ± sd over the test plans of each level (a plan whose ground truth is 0 "
      "has no ratio; those are counted under *undef.*). dev = the mean over plans of abs(ratio − 1).\n\n"
      "| features | level | plans | θ/θ* | dev θ | β/β* | dev β | θ MAE | β MAE | undef. θ/β |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n" +
      t.md;
  c.write_csv(c.report.id + ".csv", t.csv);
  if (t.identity) md += std::string("\n") + kIdentityNote + "\n";
  const bool per_level = t.all_numeric && !t.samples.empty() && t.samples.begin()->second.size() > 1;
  md += "\n" + c.plot(c.report.id, per_level ? ratio_per_level_plot(c, t) : predicted_against_truth_plot(c, t));
  std::vector<Claim> claims;
  for (const auto& [series, levels] : t.samples) add_fig3_claims(claims, series, levels, t.all_numeric);
  if (t.samples.count("ours") && t.samples["ours"].size() >= 2) add_own_features_goal(claims, t.samples["ours"]);
  if (t.samples.count("paper") && t.samples.count("ours")) add_features_comparison(claims, t.samples["ours"], t.samples["paper"]);
  md += claims_markdown(claims);
  if (c.report.options.contains("paper"))
    md += "\n**Paper:** " + c.report.options["paper"].get<std::string>() + "\n";
  return md;
}

}  // namespace explica::pipelines
