// Reports on using the learned model: plan selection (Fig. 4) and FF-EXPD synthesis (Figs. 5, 6,
// the plan-length table, the blocks study).
#include <fmt/core.h>

#include <cmath>
#include <map>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/evaluate/statistics.hpp"
#include "stages/select.hpp"

namespace explica::pipelines {
namespace {

using stages::evaluate::paired_t_test;
using stages::evaluate::summarize;

std::string number(double v, int digits = 3) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–"; }
std::string p_text(double p) { return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.4f}", p); }

// "SERIES/LEVEL" -> (series, level); a label without '/' is its own level in series "".
std::pair<std::string, std::string> split_label(const std::string& label) {
  const auto slash = label.find('/');
  if (slash == std::string::npos) return {"", label};
  return {label.substr(0, slash), label.substr(slash + 1)};
}

// The problem a plan solves: plan ids are "<problem_id>/<planner>".
std::string problem_of(const std::string& plan_id) { return plan_id.substr(0, plan_id.rfind('/')); }

}  // namespace

std::string write_selection_report(const ReportContext& c) {
  std::string csv = "by,level,sets,expd_true,expd_sd,rand_true,rand_sd,oracle_true,oracle_sd,expd_over_oracle,p_expd_vs_rand\n";
  std::string md =
      "Ground-truth value (θ* or β*) of the plan each method chose from a candidate set (20 plans for one public goal "
      "G), mean ± sd over the sets; p: paired t-test EXPD vs RAND over the sets.\n\n"
      "| by | level | sets | EXPD-SELECT | RAND-SELECT | ORACLE-SELECT | EXPD/ORACLE | p (EXPD vs RAND) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::string> series_rows;
  for (const auto& [label, step] : c.report.inputs) {
    const auto [by, level] = split_label(label);
    std::map<std::string, std::map<std::string, double>> value;  // method -> set -> truth
    formats::RecordFileSource<stages::Selection> source(c.input_path(step));
    stages::Selection s;
    while (source.next(s)) {
      const bool beta = (by == "beta") || (by.empty() && s.by == "beta");
      value[s.method][s.candidate_set] = beta ? s.beta_true : s.theta_true;
    }
    std::vector<double> expd, rand, oracle;
    for (const auto& [set, v] : value["expd"]) {
      if (!value["rand"].count(set) || !value["oracle"].count(set)) continue;
      expd.push_back(v);
      rand.push_back(value["rand"][set]);
      oracle.push_back(value["oracle"][set]);
    }
    const auto e = summarize(expd), r = summarize(rand), o = summarize(oracle);
    const auto t = paired_t_test(expd, rand);
    const double ratio = o.mean > 0 ? e.mean / o.mean : NAN;
    const std::string row = fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", by, level, e.n, e.mean, e.sd, r.mean, r.sd,
                                        o.mean, o.sd, ratio, t.p_value);
    csv += row;
    series_rows[by] += row;
    md += fmt::format("| {} | {} | {} | {} ± {} | {} ± {} | {} ± {} | {} | {} |\n", by, level, e.n, number(e.mean),
                      number(e.sd), number(r.mean), number(r.sd), number(o.mean), number(o.sd), number(ratio),
                      p_text(t.p_value));
  }
  c.write_csv(c.report.id + ".csv", csv);
  for (const auto& [by, rows] : series_rows) {
    const std::string data = c.report.id + "-" + (by.empty() ? "all" : by) + ".csv";
    c.write_csv(data, rows);
    const std::string path = (c.directory / data).string();
    const std::string name = c.report.id + "-" + (by.empty() ? "all" : by);
    md += "\n" + c.plot(name, fmt::format("set title '{} ({})'\nset xlabel 'maximum number of hidden goals'\n"
                                          "set ylabel 'ground truth of the chosen plan'\nset yrange [0:1.05]\n"
                                          "plot '{}' using 2:4:5 with yerrorlines lw 2 pt 7 title 'EXPD-SELECT', "
                                          "'{}' using 2:6:7 with yerrorlines lw 2 pt 5 title 'RAND-SELECT', "
                                          "'{}' using 2:8 with linespoints lw 1 dt 2 pt 9 title 'ORACLE-SELECT'",
                                          c.report.title, by.empty() ? "θ" : by, path, path, path));
  }
  if (c.report.options.contains("paper")) md += "\n**Paper:** " + c.report.options["paper"].get<std::string>() + "\n";
  return md;
}

std::string write_synthesis_report(const ReportContext& c) {
  // Inputs come in pairs per trial: "baseline/TRIAL" and "expd/TRIAL" (Score records).  Plans are
  // paired by problem; options.max_baseline_theta keeps only problems whose baseline plan has a
  // predicted θ below it (the paper keeps FF plans with predicted θ < 0.85).
  const double keep_below = c.report.options.value("max_baseline_theta", 2.0);
  const std::string baseline_name = c.report.options.value("baseline", "FF");
  const std::string expd_name = c.report.options.value("expd", "FF-EXPD");
  std::map<std::string, std::map<std::string, std::map<std::string, formats::Score>>> trials;  // trial -> series -> problem
  for (const auto& [label, step] : c.report.inputs) {
    const auto [series, trial] = split_label(label);
    formats::RecordFileSource<formats::Score> source(c.input_path(step));
    formats::Score s;
    while (source.next(s)) trials[trial][series][problem_of(s.plan_id)] = s;
  }
  std::string csv =
      "trial,problems,base_theta,base_theta_sd,expd_theta,expd_theta_sd,p_theta,base_beta,base_beta_sd,expd_beta,"
      "expd_beta_sd,p_beta,base_length,expd_length,length_increase\n";
  std::string md = fmt::format(
      "Ground-truth θ* and β* of the plans {0} and {1} made for the same problems (mean ± sd), paired t-test p-values; "
      "problems kept: {2}.\n\n| trial | problems | θ* {0} | θ* {1} | p θ | β* {0} | β* {1} | p β | length {0} | "
      "length {1} | length change |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
      baseline_name, expd_name,
      keep_below <= 1 ? fmt::format("those whose {} plan has predicted θ < {}", baseline_name, keep_below) : "all");
  std::vector<double> all_base_theta, all_expd_theta, all_base_len, all_expd_len;
  for (const auto& [trial, series] : trials) {
    const auto base_it = series.find("baseline"), expd_it = series.find("expd");
    if (base_it == series.end() || expd_it == series.end()) continue;
    std::vector<double> bt, et, bb, eb, bl, el;
    for (const auto& [problem, base] : base_it->second) {
      const auto e = expd_it->second.find(problem);
      if (e == expd_it->second.end() || !(base.theta < keep_below)) continue;
      bt.push_back(base.theta_true);
      et.push_back(e->second.theta_true);
      bb.push_back(base.beta_true);
      eb.push_back(e->second.beta_true);
      bl.push_back(double(base.plan_length));
      el.push_back(double(e->second.plan_length));
    }
    all_base_theta.insert(all_base_theta.end(), bt.begin(), bt.end());
    all_expd_theta.insert(all_expd_theta.end(), et.begin(), et.end());
    all_base_len.insert(all_base_len.end(), bl.begin(), bl.end());
    all_expd_len.insert(all_expd_len.end(), el.begin(), el.end());
    const auto sbt = summarize(bt), set = summarize(et), sbb = summarize(bb), seb = summarize(eb), sbl = summarize(bl),
               sel = summarize(el);
    const auto pt = paired_t_test(et, bt), pb = paired_t_test(eb, bb);
    const double increase = sbl.mean > 0 ? sel.mean / sbl.mean - 1 : NAN;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", trial, sbt.n, sbt.mean, sbt.sd, set.mean, set.sd,
                       pt.p_value, sbb.mean, sbb.sd, seb.mean, seb.sd, pb.p_value, sbl.mean, sel.mean, increase);
    md += fmt::format("| {} | {} | {} ± {} | {} ± {} | {} | {} ± {} | {} ± {} | {} | {} | {} | {:+.1f} % |\n", trial, sbt.n,
                      number(sbt.mean), number(sbt.sd), number(set.mean), number(set.sd), p_text(pt.p_value),
                      number(sbb.mean), number(sbb.sd), number(seb.mean), number(seb.sd), p_text(pb.p_value),
                      number(sbl.mean, 1), number(sel.mean, 1), 100 * increase);
  }
  if (!all_base_theta.empty()) {
    const auto pt = paired_t_test(all_expd_theta, all_base_theta);
    const double increase = summarize(all_expd_len).mean / summarize(all_base_len).mean - 1;
    md += fmt::format("| all | {} | {} | {} | {} |  |  |  | {} | {} | {:+.1f} % |\n", all_base_theta.size(),
                      number(summarize(all_base_theta).mean), number(summarize(all_expd_theta).mean), p_text(pt.p_value),
                      number(summarize(all_base_len).mean, 1), number(summarize(all_expd_len).mean, 1), 100 * increase);
  }
  c.write_csv(c.report.id + ".csv", csv);
  const std::string path = (c.directory / (c.report.id + ".csv")).string();
  md += "\n" + c.plot(c.report.id, fmt::format("set title '{}'\nset xlabel 'trial'\nset ylabel 'ground truth'\n"
                                               "set yrange [0:1.05]\nset style data histograms\nset style fill solid 0.6\n"
                                               "set boxwidth 0.9\nplot '{}' using 3:xtic(1) title 'θ* {}', '' using 5 "
                                               "title 'θ* {}', '' using 8 title 'β* {}', '' using 10 title 'β* {}'",
                                               c.report.title, path, baseline_name, expd_name, baseline_name, expd_name));
  if (c.report.options.contains("paper")) md += "\n**Paper:** " + c.report.options["paper"].get<std::string>() + "\n";
  return md;
}

}  // namespace explica::pipelines
