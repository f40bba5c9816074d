// Reports on how well predicted θ, β match the ground truth: summary and Fig. 3.
#include <fmt/core.h>

#include <cmath>
#include <map>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/evaluate/statistics.hpp"

namespace explica::pipelines {
namespace {

using stages::evaluate::summarize;

struct PredictionSample {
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

double mean_abs_deviation_from_one(const std::vector<double>& ratios) {
  if (ratios.empty()) return NAN;
  double sum = 0;
  for (double r : ratios) sum += std::fabs(r - 1);
  return sum / double(ratios.size());
}

std::string number(double v, int digits = 3) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–"; }

}  // namespace

std::string write_summary_report(const ReportContext& c) {
  std::string csv = "input,plans,theta_mean,theta_true_mean,beta_mean,beta_true_mean,plan_length_mean\n";
  std::string md = "| input | plans | θ predicted | θ* | β predicted | β* | plan length |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [label, step] : c.report.inputs) {
    const PredictionSample s = read_sample(c.input_path(step));
    const auto t = summarize(s.theta), tt = summarize(s.theta_true), b = summarize(s.beta), bt = summarize(s.beta_true),
               l = summarize(s.length);
    csv += fmt::format("{},{},{},{},{},{},{}\n", label, s.plans, t.mean, tt.mean, b.mean, bt.mean, l.mean);
    md += fmt::format("| {} | {} | {} ± {} | {} ± {} | {} ± {} | {} ± {} | {} |\n", label, s.plans, number(t.mean),
                      number(t.sd), number(tt.mean), number(tt.sd), number(b.mean), number(b.sd), number(bt.mean),
                      number(bt.sd), number(l.mean, 1));
  }
  c.write_csv(c.report.id + ".csv", csv);
  return md;
}

std::string write_prediction_ratio_report(const ReportContext& c) {
  std::string csv =
      "series,level,plans,theta_ratio_mean,theta_ratio_sd,beta_ratio_mean,beta_ratio_sd,theta_mean_abs_ratio_error,"
      "beta_mean_abs_ratio_error,theta_mae,beta_mae,theta_undefined,beta_undefined\n";
  std::string md =
      "θ_CRF/θ* and β_CRF/β* per plan, mean ± sd over the test plans of each level (a plan whose ground truth is 0 "
      "has no ratio; those are counted under *undef.*). dev = the mean over plans of abs(ratio − 1).\n\n"
      "| features | level | plans | θ/θ* | dev θ | β/β* | dev β | θ MAE | β MAE | undef. θ/β |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::string> series_data;  // series -> its CSV rows, for the plot
  for (const auto& [label, step] : c.report.inputs) {
    const auto slash = label.find('/');
    const std::string series = slash == std::string::npos ? "model" : label.substr(0, slash);
    const std::string level = slash == std::string::npos ? label : label.substr(slash + 1);
    const PredictionSample s = read_sample(c.input_path(step));
    const auto tr = summarize(s.theta_ratio), br = summarize(s.beta_ratio);
    double theta_mae = 0, beta_mae = 0;
    for (std::size_t i = 0; i < s.plans; ++i) {
      theta_mae += std::fabs(s.theta[i] - s.theta_true[i]) / double(s.plans);
      beta_mae += std::fabs(s.beta[i] - s.beta_true[i]) / double(s.plans);
    }
    const double tdev = mean_abs_deviation_from_one(s.theta_ratio), bdev = mean_abs_deviation_from_one(s.beta_ratio);
    const std::string row = fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", series, level, s.plans, tr.mean,
                                        tr.sd, br.mean, br.sd, tdev, bdev, theta_mae, beta_mae,
                                        s.plans - s.theta_ratio.size(), s.plans - s.beta_ratio.size());
    csv += row;
    series_data[series] += row;
    md += fmt::format("| {} | {} | {} | {} ± {} | {} | {} ± {} | {} | {} | {} | {}/{} |\n", series, level, s.plans,
                      number(tr.mean), number(tr.sd), number(tdev), number(br.mean), number(br.sd), number(bdev),
                      number(theta_mae), number(beta_mae), s.plans - s.theta_ratio.size(), s.plans - s.beta_ratio.size());
  }
  c.write_csv(c.report.id + ".csv", csv);
  std::string plot_body = fmt::format(
      "set title '{}'\nset xlabel 'maximum number of hidden goals'\nset ylabel 'predicted / ground truth'\n"
      "set yrange [0:2]\nset xrange [0.5:6.5]\nplot ",
      c.report.title);
  bool first = true;
  int column_style = 1;
  for (const auto& [series, rows] : series_data) {
    const std::string data = c.report.id + "-" + series + ".csv";
    c.write_csv(data, rows);
    const std::string path = (c.directory / data).string();
    plot_body += fmt::format(
        "{}'{}' using ($2-0.05):4:5 with yerrorlines lw 2 pt 7 lc {} title 'θ ratio ({})', "
        "'{}' using ($2+0.05):6:7 with yerrorlines lw 2 pt 5 dt 2 lc {} title 'β ratio ({})'",
        first ? "" : ", ", path, column_style, series, path, column_style, series);
    first = false;
    ++column_style;
  }
  plot_body += ", 1 with lines lc 'black' dt 3 notitle";
  md += "\n" + c.plot(c.report.id, plot_body);
  if (c.report.options.contains("paper"))
    md += "\n**Paper:** " + c.report.options["paper"].get<std::string>() + "\n";
  return md;
}

}  // namespace explica::pipelines
