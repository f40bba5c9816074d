// The noise pipeline's report: as the panel's label noise grows, how Fig. 3's prediction ratio
// θ_CRF/θ* (and β) and Fig. 4's EXPD-SELECT/ORACLE-SELECT move, with the paper's feature
// templates against ours.  Inputs "scores/FEATURES/NOISE" (Score records of a test set) and
// "theta/FEATURES/NOISE", "beta/FEATURES/NOISE" (Selection records of candidate sets).
#include <fmt/core.h>

#include <cmath>
#include <map>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/reports/report_claims.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/evaluate/statistics.hpp"
#include "stages/select.hpp"

namespace explica::pipelines {
namespace {

using stages::evaluate::paired_t_test;
using stages::evaluate::summarize;

struct Cell {
  std::vector<double> theta_ratio, beta_ratio, theta_dev, beta_dev;
  std::vector<double> expd[2], rand[2], oracle[2];  // [theta, beta] per candidate set
};
using Cells = std::map<std::string, std::map<double, Cell>>;  // features -> noise -> data

Cells read_cells(const ReportContext& c) {
  Cells cells;
  for (const auto& [label, step] : c.report.inputs) {
    const auto a = label.find('/'), b = label.rfind('/');
    if (a == std::string::npos || a == b)
      throw cli::InputError("report " + c.report.id + ": input '" + label + "' is not KIND/FEATURES/NOISE");
    const std::string kind = label.substr(0, a), features = label.substr(a + 1, b - a - 1);
    const double noise = std::stod(label.substr(b + 1));
    Cell& cell = cells[features][noise];
    if (kind == "scores") {
      formats::RecordFileSource<formats::Score> source(c.input_path(step));
      formats::Score s;
      while (source.next(s)) {
        if (s.theta_true > 0) cell.theta_ratio.push_back(s.theta / s.theta_true);
        if (s.beta_true > 0) cell.beta_ratio.push_back(s.beta / s.beta_true);
      }
      for (double r : cell.theta_ratio) cell.theta_dev.push_back(std::fabs(r - 1));
      for (double r : cell.beta_ratio) cell.beta_dev.push_back(std::fabs(r - 1));
    } else {
      const int m = kind == "beta" ? 1 : 0;
      std::map<std::string, std::map<std::string, double>> value;  // method -> set -> truth
      formats::RecordFileSource<stages::Selection> source(c.input_path(step));
      stages::Selection s;
      while (source.next(s)) value[s.method][s.candidate_set] = m ? s.beta_true : s.theta_true;
      for (const auto& [set, v] : value["expd"]) {
        if (!value["rand"].count(set) || !value["oracle"].count(set)) continue;
        cell.expd[m].push_back(v);
        cell.rand[m].push_back(value["rand"][set]);
        cell.oracle[m].push_back(value["oracle"][set]);
      }
    }
  }
  return cells;
}

constexpr const char* kNoiseHeader =
    "features,noise,plans,theta_ratio,theta_ratio_sd,beta_ratio,beta_ratio_sd,theta_dev,beta_dev,sets,"
    "theta_expd_over_oracle,beta_expd_over_oracle,theta_p_expd_vs_rand,beta_p_expd_vs_rand\n";

// The table: its CSV, its Markdown rows, each feature set's CSV rows and the plot's y range.
struct NoiseTable {
  std::string csv = kNoiseHeader, md;
  std::map<std::string, std::string> rows;
  std::vector<double> low, high;
};

NoiseTable noise_table(const Cells& cells) {
  NoiseTable t;
  for (const auto& [features, by_noise] : cells)
    for (const auto& [noise, cell] : by_noise) {
      const auto tr = summarize(cell.theta_ratio), br = summarize(cell.beta_ratio);
      double ratio[2] = {NAN, NAN}, p[2] = {1, 1};
      for (int m = 0; m < 2; ++m)
        if (!cell.expd[m].empty()) {
          ratio[m] = summarize(cell.expd[m]).mean / summarize(cell.oracle[m]).mean;
          p[m] = paired_t_test(cell.expd[m], cell.rand[m]).p_value;
        }
      t.low.insert(t.low.end(), {tr.mean - tr.sd, br.mean - br.sd, ratio[0], ratio[1]});
      t.high.insert(t.high.end(), {tr.mean + tr.sd, br.mean + br.sd, ratio[0], ratio[1]});
      const std::string row =
          fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", features, noise, tr.n, tr.mean, tr.sd, br.mean, br.sd,
                      summarize(cell.theta_dev).mean, summarize(cell.beta_dev).mean, cell.expd[0].size(), ratio[0],
                      ratio[1], p[0], p[1]);
      t.csv += row;
      t.rows[features] += row;
      t.md += fmt::format("| {} | {:.0f} % | {} | {} ± {} | {} | {} ± {} | {} | {} | {} | {} | {} | {} |\n", features,
                          100 * noise, tr.n, number_text(tr.mean), number_text(tr.sd),
                          number_text(summarize(cell.theta_dev).mean), number_text(br.mean), number_text(br.sd),
                          number_text(summarize(cell.beta_dev).mean), cell.expd[0].size(), number_text(ratio[0]),
                          p_text(p[0]), number_text(ratio[1]), p_text(p[1]));
    }
  return t;
}

// The two plots (ratio and EXPD/ORACLE against noise), writing each feature set's CSV.
std::string noise_plots(const ReportContext& c, const NoiseTable& t) {
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"};
  std::string ratio_plot = fmt::format("set title 'Fig. 3 under label noise: θ_{{CRF}}/θ* and β_{{CRF}}/β*'\n"
                                       "set xlabel 'label noise p of every annotator'\nset ylabel 'predicted / ground truth'\n"
                                       "{}\nset xrange [-0.03:0.33]\nplot ",
                                       yrange_covering(t.low, t.high, 0.5, 1.5));
  std::string select_plot = "set title 'Fig. 4 under label noise: EXPD-SELECT / ORACLE-SELECT'\n"
                            "set xlabel 'label noise p of every annotator'\nset ylabel 'EXPD / ORACLE (ground truth)'\n"
                            "set yrange [0:1.1]\nset xrange [-0.03:0.33]\nplot ";
  int k = 0;
  for (const auto& [features, text] : t.rows) {
    const std::string data = c.report.id + "-" + features + ".csv";
    c.write_csv(data, kNoiseHeader + text);
    const double dx = (k == 0 ? -0.004 : 0.004);
    const int pt = k == 0 ? 7 : 6, dt = k == 0 ? 1 : 2;
    ratio_plot += fmt::format("{}'{}' using ($2{:+.3f}):4:5 with yerrorlines lw 2 pt {} dt {} lc rgb '{}' title 'θ ratio ({})', "
                              "'{}' using ($2{:+.3f}):6:7 with yerrorlines lw 2 pt {} dt {} lc rgb '{}' title 'β ratio ({})'",
                              k ? ", " : "", data, dx, pt, dt, colours[2 * k % 4], features, data, -dx, pt - 2, dt,
                              colours[(2 * k + 1) % 4], features);
    select_plot += fmt::format("{}'{}' using 2:11 with linespoints lw 2 pt {} dt {} lc rgb '{}' title 'θ* ({})', "
                               "'{}' using 2:12 with linespoints lw 2 pt {} dt {} lc rgb '{}' title 'β* ({})'",
                               k ? ", " : "", data, pt, dt, colours[2 * k % 4], features, data, pt - 2, dt,
                               colours[(2 * k + 1) % 4], features);
    ++k;
  }
  ratio_plot += ", 1 with lines lc 'black' dt 3 notitle";
  return "\n" + c.plot(c.report.id + "-ratio", ratio_plot) + "\n" + c.plot(c.report.id + "-select", select_plot);
}

// Beyond the paper: what noise does, and which features bear it better.
std::vector<Claim> noise_claims(Cells& cells) {
  std::vector<Claim> claims;
  for (const auto& [features, by_noise] : cells) {
    if (by_noise.size() < 2) continue;
    const Cell& clean = by_noise.begin()->second;
    const Cell& noisy = by_noise.rbegin()->second;
    const auto w = welch_t_test(noisy.beta_dev, clean.beta_dev);
    claims.push_back({fmt::format("{} features: β's prediction degrades as label noise grows", features),
                      w.difference > 0 && w.p_value < 0.05,
                      fmt::format("mean abs(β ratio − 1) {:.3f} at {:.0f} % vs {:.3f} at {:.0f} %; Welch t-test p = {}",
                                  summarize(noisy.beta_dev).mean, 100 * by_noise.rbegin()->first,
                                  summarize(clean.beta_dev).mean, 100 * by_noise.begin()->first, p_text(w.p_value))});
    std::string listing, failing;
    for (const auto& [noise, cell] : by_noise) {
      if (cell.expd[0].empty()) continue;
      const auto t = paired_t_test(cell.expd[0], cell.rand[0]);
      listing += fmt::format("{}{:.0f} %: p = {}", listing.empty() ? "" : "; ", 100 * noise, p_text(t.p_value));
      if (!(t.mean_difference > 0 && t.p_value < 0.05)) failing += fmt::format("{}{:.0f} %", failing.empty() ? "" : ", ", 100 * noise);
    }
    if (!listing.empty())
      claims.push_back({fmt::format("{} features: EXPD-SELECT beats RAND-SELECT on θ* at every noise level", features),
                        failing.empty(), "paired t-tests " + listing + (failing.empty() ? "" : " (not at " + failing + ")")});
  }
  if (cells.count("paper") && cells.count("ours")) {
    std::vector<double> paper_dev, ours_dev;
    for (const auto& [noise, cell] : cells["ours"]) {
      const auto it = cells["paper"].find(noise);
      if (it == cells["paper"].end()) continue;
      ours_dev.push_back(summarize(cell.theta_dev).mean + summarize(cell.beta_dev).mean);
      paper_dev.push_back(summarize(it->second.theta_dev).mean + summarize(it->second.beta_dev).mean);
    }
    const auto t = paired_t_test(paper_dev, ours_dev);
    claims.push_back({"Our features predict the panel better than the paper's across noise levels",
                      t.n >= 2 ? std::optional<bool>(t.mean_difference > 0 && t.p_value < 0.05) : std::nullopt,
                      fmt::format("dev θ + dev β, mean over {} noise levels: paper {:.3f}, ours {:.3f}; paired t-test over "
                                  "the levels p = {}",
                                  t.n, summarize(paper_dev).mean, summarize(ours_dev).mean, p_text(t.p_value))});
  }
  return claims;
}

}  // namespace

// Sections: the table (noise_table), the plots, the claims.
std::string write_noise_report(const ReportContext& c) {
  Cells cells = read_cells(c);
  const NoiseTable t = noise_table(cells);
  std::string md =
      "Per label-noise level p of the panel (every annotator's labels replaced by a random task or ∅ with probability "
      "p; the panel otherwise as in the figures): Fig. 3's ratio on one test set (mean ± sd over plans; dev = mean "
      "abs(ratio − 1)) and Fig. 4's EXPD-SELECT / ORACLE-SELECT of the chosen plan's ground truth (p: paired t-test EXPD "
      "vs RAND over the candidate sets).\n\n"
      "| features | noise | plans | θ/θ* | dev θ | β/β* | dev β | sets | EXPD/ORACLE θ* | p θ | EXPD/ORACLE β* | p β |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  md += t.md;
  c.write_csv(c.report.id + ".csv", t.csv);
  md += noise_plots(c, t);
  md += claims_markdown(noise_claims(cells), "Beyond the paper, checked on this run");
  md += "\nThe paper has no noise experiment; its claims are checked in the figure pipelines' reports.\n";
  return md;
}

}  // namespace explica::pipelines
