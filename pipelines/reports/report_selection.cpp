// Reports on using the learned model: plan selection (Fig. 4) and FF-EXPD synthesis (Figs. 5, 6,
// the plan-length table, the blocks study).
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
#include "stages/select.hpp"

namespace explica::pipelines {
namespace {

using stages::evaluate::paired_t_test;
using stages::evaluate::summarize;

std::string number(double v, int digits = 3) { return number_text(v, digits); }

// "SERIES/LEVEL" -> (series, level); a label without '/' is its own level in series "".
std::pair<std::string, std::string> split_label(const std::string& label) {
  const auto slash = label.find('/');
  if (slash == std::string::npos) return {"", label};
  return {label.substr(0, slash), label.substr(slash + 1)};
}

// The problem a plan solves: plan ids are "<problem_id>/<planner>".
std::string problem_of(const std::string& plan_id) { return plan_id.substr(0, plan_id.rfind('/')); }

constexpr const char* kSelectionHeader =
    "by,level,sets,expd_true,expd_sd,rand_true,rand_sd,oracle_true,oracle_sd,expd_over_oracle,p_expd_vs_rand,"
    "p_expd_vs_oracle\n";

// One level of one measure: the ground truth of the plan each method chose, per candidate set.
struct SelectionLevel {
  std::string level;
  std::vector<double> expd, rand, oracle;
  stages::evaluate::PairedTTest vs_rand, vs_oracle;
};

// The selection report's table: its CSV, its Markdown rows and what the plots and claims read.
struct SelectionTable {
  std::string csv = kSelectionHeader, md;
  std::map<std::string, std::vector<SelectionLevel>> by_levels;
  std::map<std::string, std::string> series_rows;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> bars;  // by -> (low, high)
  bool identity = true;
};

SelectionTable selection_table(const ReportContext& c) {
  SelectionTable t;
  for (const auto& [label, step] : c.report.inputs) {
    const auto [by, level] = split_label(label);
    std::map<std::string, std::map<std::string, double>> value;  // method -> set -> truth
    formats::RecordFileSource<stages::Selection> source(c.input_path(step));
    stages::Selection s;
    while (source.next(s)) {
      const bool beta = (by == "beta") || (by.empty() && s.by == "beta");
      value[s.method][s.candidate_set] = beta ? s.beta_true : s.theta_true;
    }
    SelectionLevel l;
    l.level = level;
    for (const auto& [set, v] : value["expd"]) {
      if (!value["rand"].count(set) || !value["oracle"].count(set)) continue;
      l.expd.push_back(v);
      l.rand.push_back(value["rand"][set]);
      l.oracle.push_back(value["oracle"][set]);
      t.identity = t.identity && std::fabs(v - value["oracle"][set]) < 1e-12;
    }
    const auto e = summarize(l.expd), r = summarize(l.rand), o = summarize(l.oracle);
    l.vs_rand = paired_t_test(l.expd, l.rand);
    l.vs_oracle = paired_t_test(l.expd, l.oracle);
    const double ratio = o.mean > 0 ? e.mean / o.mean : NAN;
    const std::string row = fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", by, level, e.n, e.mean, e.sd, r.mean,
                                        r.sd, o.mean, o.sd, ratio, l.vs_rand.p_value, l.vs_oracle.p_value);
    t.csv += row;
    t.series_rows[by] += row;
    t.bars[by].first.insert(t.bars[by].first.end(), {e.mean - e.sd, r.mean - r.sd, o.mean - o.sd});
    t.bars[by].second.insert(t.bars[by].second.end(), {e.mean + e.sd, r.mean + r.sd, o.mean + o.sd});
    t.md += fmt::format("| {} | {} | {} | {} ± {} | {} ± {} | {} ± {} | {} | {} | {} |\n", by, level, e.n, number(e.mean),
                        number(e.sd), number(r.mean), number(r.sd), number(o.mean), number(o.sd), number(ratio),
                        p_text(l.vs_rand.p_value), p_text(l.vs_oracle.p_value));
    t.by_levels[by].push_back(std::move(l));
  }
  return t;
}

// One plot per measure (writing its CSV): three methods, three colours, dashes and markers,
// shifted apart so none hides another.
std::string selection_plots(const ReportContext& c, SelectionTable& t) {
  std::string md;
  for (const auto& [by, rows] : t.series_rows) {
    const std::string data = c.report.id + "-" + (by.empty() ? "all" : by) + ".csv";
    c.write_csv(data, kSelectionHeader + rows);
    const std::string name = c.report.id + "-" + (by.empty() ? "all" : by);
    const std::string measure = by == "beta" ? "β" : "θ";
    md += "\n" + c.plot(name, fmt::format("set title '{} ({})'\nset xlabel 'maximum number of hidden goals'\n"
                                          "set ylabel 'ground truth {}* of the chosen plan'\n{}\nset xrange [0.5:6.5]\n"
                                          "plot '{}' using ($2-0.1):4:5 with yerrorlines lw 2 pt 7 dt 1 lc rgb '#1f77b4' "
                                          "title 'EXPD-SELECT', "
                                          "'{}' using 2:6:7 with yerrorlines lw 2 pt 5 dt 2 lc rgb '#ff7f0e' title "
                                          "'RAND-SELECT', "
                                          "'{}' using ($2+0.1):8:9 with yerrorlines lw 2 pt 6 ps 1.5 dt 4 lc rgb '#2ca02c' "
                                          "title 'ORACLE-SELECT'",
                                          gnuplot_text(c.report.title), measure, measure,
                                          yrange_covering(t.bars[by].first, t.bars[by].second, 0, 1), data, data, data));
  }
  return md;
}

using Levels = std::vector<SelectionLevel>;

// On a domain of the user's own: EXPD-SELECT beats RAND-SELECT (paired t-test, p < 0.05) at every level.
void add_own_domain_claim(std::vector<Claim>& claims, const std::string& m, const Levels& levels) {
  std::string listing, failing;
  for (const auto& l : levels) {
    listing += fmt::format("{}{}: gap {:.3f}, p = {}", listing.empty() ? "" : "; ", l.level, l.vs_rand.mean_difference,
                           p_text(l.vs_rand.p_value));
    if (!(l.vs_rand.p_value < 0.05 && l.vs_rand.mean_difference > 0)) failing += (failing.empty() ? "" : ", ") + l.level;
  }
  claims.push_back({fmt::format("{}: EXPD-SELECT chooses significantly better plans than RAND-SELECT (p < 0.05)", m),
                    failing.empty(),
                    fmt::format("paired t-tests over the candidate sets, {}{}", listing,
                                failing.empty() ? "" : fmt::format(" (not at {})", failing))});
}

// Fig. 4's trend: alike at the first level, diverging as the oscillation grows, RAND-SELECT
// getting worse.
void add_fig4_trend_claims(std::vector<Claim>& claims, const std::string& m, const Levels& levels) {
  const SelectionLevel& first = levels.front();
  const SelectionLevel& last = levels.back();
  const double gap_first = summarize(first.expd).mean - summarize(first.rand).mean;
  claims.push_back({fmt::format("Fig. 4, {}: EXPD-SELECT and RAND-SELECT are alike at level {}", m, first.level),
                    first.vs_rand.p_value >= 0.001,
                    fmt::format("gap {:.3f}, paired t-test p = {} (alike = not significant at the paper's 0.001 level)",
                                gap_first, p_text(first.vs_rand.p_value))});
  if (levels.size() < 2) return;
  std::vector<double> d_first, d_last;
  for (std::size_t i = 0; i < first.expd.size(); ++i) d_first.push_back(first.expd[i] - first.rand[i]);
  for (std::size_t i = 0; i < last.expd.size(); ++i) d_last.push_back(last.expd[i] - last.rand[i]);
  const auto w = welch_t_test(d_last, d_first);
  claims.push_back(
      {fmt::format("Fig. 4, {}: the two diverge as the oscillation grows", m), w.difference > 0 && w.p_value < 0.05,
       fmt::format("gap EXPD − RAND {:.3f} at level {} vs {:.3f} at level {}; Welch t-test on the per-set gaps p = {}",
                   summarize(d_last).mean, last.level, summarize(d_first).mean, first.level, p_text(w.p_value))});
  const auto rt = welch_t_test(first.rand, last.rand);
  claims.push_back({fmt::format("Fig. 4, {}: RAND-SELECT's performance decreases as the oscillation increases", m),
                    rt.difference > 0 && rt.p_value < 0.05,
                    fmt::format("RAND-SELECT {:.3f} at level {} vs {:.3f} at level {}; Welch t-test p = {}",
                                summarize(first.rand).mean, first.level, summarize(last.rand).mean, last.level,
                                p_text(rt.p_value))});
}

// Significance per level as the paper states it (θ: 0.001 at levels 2-6; β: 0.01 at 3, 5 and 6).
void add_fig4_significance_claim(std::vector<Claim>& claims, const std::string& m, bool beta, const Levels& levels) {
  const double alpha = beta ? 0.01 : 0.001;
  std::vector<std::string> wanted = beta ? std::vector<std::string>{"3", "5", "6"} : std::vector<std::string>{};
  if (!beta)
    for (std::size_t i = 1; i < levels.size(); ++i) wanted.push_back(levels[i].level);
  std::string listing, failing;
  for (const auto& l : levels) {
    if (std::find(wanted.begin(), wanted.end(), l.level) == wanted.end()) continue;
    listing += fmt::format("{}{}: p = {}", listing.empty() ? "" : "; ", l.level, p_text(l.vs_rand.p_value));
    if (!(l.vs_rand.p_value < alpha && l.vs_rand.mean_difference > 0)) failing += (failing.empty() ? "" : ", ") + l.level;
  }
  if (listing.empty()) return;
  claims.push_back({fmt::format("Fig. 4, {}: EXPD-SELECT is significantly better than RAND-SELECT at the {} level "
                                "at levels {}",
                                m, alpha, beta ? "3, 5 and 6" : "2–6 (all but 1)"),
                    failing.empty(),
                    fmt::format("paired t-tests, {}{}", listing, failing.empty() ? "" : fmt::format(" (not at {})", failing))});
}

// The bounds: below ORACLE-SELECT, above RAND-SELECT, at every level; for θ, the project's goal
// of 0.95 × ORACLE-SELECT.
void add_bounds_claims(std::vector<Claim>& claims, const std::string& m, bool beta, const Levels& levels) {
  std::string between, outside;
  for (const auto& l : levels) {
    const double e = summarize(l.expd).mean, r = summarize(l.rand).mean, o = summarize(l.oracle).mean;
    between += fmt::format("{}{}: {:.3f} < {:.3f} (p = {}) < {:.3f} (p = {})", between.empty() ? "" : "; ", l.level, r,
                           e, p_text(l.vs_rand.p_value), o, p_text(l.vs_oracle.p_value));
    if (!(r < e && e < o)) outside += (outside.empty() ? "" : ", ") + l.level;
  }
  claims.push_back({fmt::format("{}: RAND-SELECT < EXPD-SELECT < ORACLE-SELECT at every level", m), outside.empty(),
                    "RAND < EXPD (p EXPD vs RAND) < ORACLE (p EXPD vs ORACLE) per level: " + between +
                        (outside.empty() ? "" : " (not at " + outside + ")")});
  if (beta) return;
  std::string low;
  double worst = 2;
  for (const auto& l : levels) {
    const double ratio = summarize(l.expd).mean / summarize(l.oracle).mean;
    worst = std::min(worst, ratio);
    if (ratio < 0.95) low += (low.empty() ? "" : ", ") + l.level;
  }
  claims.push_back({"Our goal: EXPD-SELECT's θ* ≥ 0.95 × ORACLE-SELECT's at every level", low.empty(),
                    fmt::format("lowest EXPD/ORACLE {:.3f}{} (a threshold, no test)", worst,
                                low.empty() ? "" : " (below 0.95 at " + low + ")")});
}

}  // namespace

// Sections: the table (selection_table), the identity note, the plots, the claims.
std::string write_selection_report(const ReportContext& c) {
  SelectionTable t = selection_table(c);
  std::string md =
      "Ground-truth value (θ* or β*) of the plan each method chose from a candidate set (the plans for one public goal G: 20 in Fig. 4"
      "), mean ± sd over the sets; p: paired t-tests over the sets, EXPD vs RAND and EXPD vs ORACLE.\n\n"
      "| by | level | sets | EXPD-SELECT | RAND-SELECT | ORACLE-SELECT | EXPD/ORACLE | p (EXPD vs RAND) | p (EXPD vs "
      "ORACLE) |\n|---|---|---|---|---|---|---|---|---|\n" +
      t.md;
  c.write_csv(c.report.id + ".csv", t.csv);
  if (t.identity && !t.by_levels.empty())
    md += "\nEXPD-SELECT = ORACLE-SELECT on every set: an identity, not a finding. The candidates were labeled by the "
          "exact labeler (rover-oracle), whose rule the \"ours\" feature templates compute (optimal_progress, targets), "
          "so the predicted θ, β equal the truth and picking the best prediction is picking the best truth. Label with "
          "a panel (labeler = \"panel\") for an experiment that can fail.\n";
  md += selection_plots(c, t);

  // The paper's claims for Fig. 4 (Sec. V.A.2.b), and the upper and lower bounds.  On a domain of
  // the user's own (options.claims = "selection"), the levels are not the paper's oscillation
  // levels: the claims are the method's, not the figure's — EXPD-SELECT beats RAND-SELECT
  // (paired t-test, p < 0.05) at every level, and the same bounds.
  const bool own_domain = c.report.options.value("claims", "fig4") == "selection";
  std::vector<Claim> claims;
  for (const auto& [by, levels] : t.by_levels) {
    if (levels.empty()) continue;
    const std::string m = by == "beta" ? "predictability β*" : "explicability θ*";
    const bool beta = by == "beta";
    if (own_domain) {
      add_own_domain_claim(claims, m, levels);
    } else {
      add_fig4_trend_claims(claims, m, levels);
      add_fig4_significance_claim(claims, m, beta, levels);
    }
    add_bounds_claims(claims, m, beta, levels);
  }
  md += claims_markdown(claims);
  if (c.report.options.contains("paper")) md += "\n**Paper:** " + c.report.options["paper"].get<std::string>() + "\n";
  return md;
}

namespace {

// One trial of a synthesis report: FF's and FF-EXPD's plans for the same problems.
struct SynthesisTrial {
  std::string trial;
  double base_theta, expd_theta, base_beta, expd_beta;
  stages::evaluate::PairedTTest theta, beta;
  std::size_t n;
};

// The synthesis report's table: its CSV, its Markdown rows, each trial, and every problem kept.
struct SynthesisTable {
  std::string csv =
      "trial,problems,base_theta,base_theta_sd,expd_theta,expd_theta_sd,p_theta,base_beta,base_beta_sd,expd_beta,"
      "expd_beta_sd,p_beta,base_length,expd_length,length_increase\n";
  std::string md;
  std::vector<SynthesisTrial> done;
  std::vector<double> all_base_theta, all_expd_theta, all_base_len, all_expd_len;
  std::size_t paired = 0, differ = 0;  // problems with both plans; those whose two plans differ
};

// Inputs come in pairs per trial: "baseline/TRIAL" and "expd/TRIAL" (Score records).  Plans are
// paired by problem; only problems whose baseline plan has a predicted θ below keep_below count.
SynthesisTable synthesis_table(const ReportContext& c, double keep_below) {
  std::map<std::string, std::map<std::string, std::map<std::string, formats::Score>>> trials;  // trial -> series -> problem
  for (const auto& [label, step] : c.report.inputs) {
    const auto [series, trial] = split_label(label);
    formats::RecordFileSource<formats::Score> source(c.input_path(step));
    formats::Score s;
    while (source.next(s)) trials[trial][series][problem_of(s.plan_id)] = s;
  }
  SynthesisTable t;
  for (const auto& [trial, series] : trials) {
    const auto base_it = series.find("baseline"), expd_it = series.find("expd");
    if (base_it == series.end() || expd_it == series.end()) continue;
    std::vector<double> bt, et, bb, eb, bl, el;
    for (const auto& [problem, base] : base_it->second) {
      const auto e = expd_it->second.find(problem);
      if (e == expd_it->second.end() || !(base.theta < keep_below)) continue;
      // Two plans alike in length, cost and every predicted label are taken as the same plan
      // (the Score records carry no actions; θ* cannot tell, the panel's draws follow plan_id).
      ++t.paired;
      t.differ += base.plan_length != e->second.plan_length || base.plan_cost != e->second.plan_cost ||
                base.predicted.size() != e->second.predicted.size() ||
                !std::equal(base.predicted.begin(), base.predicted.end(), e->second.predicted.begin(),
                            [](const formats::StepLabel& a, const formats::StepLabel& b) {
                              return a.current == b.current && a.next == b.next;
                            });
      bt.push_back(base.theta_true);
      et.push_back(e->second.theta_true);
      bb.push_back(base.beta_true);
      eb.push_back(e->second.beta_true);
      bl.push_back(double(base.plan_length));
      el.push_back(double(e->second.plan_length));
    }
    t.all_base_theta.insert(t.all_base_theta.end(), bt.begin(), bt.end());
    t.all_expd_theta.insert(t.all_expd_theta.end(), et.begin(), et.end());
    t.all_base_len.insert(t.all_base_len.end(), bl.begin(), bl.end());
    t.all_expd_len.insert(t.all_expd_len.end(), el.begin(), el.end());
    const auto sbt = summarize(bt), set = summarize(et), sbb = summarize(bb), seb = summarize(eb), sbl = summarize(bl),
               sel = summarize(el);
    const auto pt = paired_t_test(et, bt), pb = paired_t_test(eb, bb);
    const double increase = sbl.mean > 0 ? sel.mean / sbl.mean - 1 : NAN;
    t.done.push_back({trial, sbt.mean, set.mean, sbb.mean, seb.mean, pt, pb, sbt.n});
    t.csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", trial, sbt.n, sbt.mean, sbt.sd, set.mean,
                         set.sd, pt.p_value, sbb.mean, sbb.sd, seb.mean, seb.sd, pb.p_value, sbl.mean, sel.mean, increase);
    t.md += fmt::format("| {} | {} | {} ± {} | {} ± {} | {} | {} ± {} | {} ± {} | {} | {} | {} | {:+.1f} % |\n", trial,
                        sbt.n, number(sbt.mean), number(sbt.sd), number(set.mean), number(set.sd), p_text(pt.p_value),
                        number(sbb.mean), number(sbb.sd), number(seb.mean), number(seb.sd), p_text(pb.p_value),
                        number(sbl.mean, 1), number(sel.mean, 1), 100 * increase);
  }
  if (!t.all_base_theta.empty()) {
    const auto pt = paired_t_test(t.all_expd_theta, t.all_base_theta);
    const double increase = summarize(t.all_expd_len).mean / summarize(t.all_base_len).mean - 1;
    t.md += fmt::format("| all | {} | {} | {} | {} |  |  |  | {} | {} | {:+.1f} % |\n", t.all_base_theta.size(),
                        number(summarize(t.all_base_theta).mean), number(summarize(t.all_expd_theta).mean),
                        p_text(pt.p_value), number(summarize(t.all_base_len).mean, 1),
                        number(summarize(t.all_expd_len).mean, 1), 100 * increase);
  }
  return t;
}

// The paper's claims for the figure options.claims names: fig5, fig6, cost or blocks.
std::vector<Claim> synthesis_claims(const std::string& which, const SynthesisTable& t, const std::string& baseline_name,
                                    const std::string& expd_name) {
  std::vector<Claim> claims;
  const auto& done = t.done;
  auto every_trial = [&](const std::string& statement, bool use_beta, double alpha) {
    std::string listing, failing;
    for (const auto& trial : done) {
      const auto& test = use_beta ? trial.beta : trial.theta;
      listing += fmt::format("{}{}: {:+.3f}, p = {}", listing.empty() ? "" : "; ", trial.trial, test.mean_difference,
                             p_text(test.p_value));
      if (!(test.p_value < alpha && test.mean_difference > 0)) failing += (failing.empty() ? "" : ", ") + trial.trial;
    }
    if (done.empty()) return;
    claims.push_back({statement, failing.empty(),
                      fmt::format("{} gain {} − {} per trial, paired t-test at the {} level: {}{}", use_beta ? "β*" : "θ*",
                                  expd_name, baseline_name, alpha, listing,
                                  failing.empty() ? "" : " (not in trial " + failing + ")")});
  };
  if (which == "fig5") {
    every_trial("Fig. 5: FF-EXPD (θ only) is significantly more explicable than FF in every trial", false, 0.05);
    std::size_t beta_better = 0, beta_less_significant = 0;
    for (const auto& trial : done) {
      beta_better += trial.beta.mean_difference > 0;
      beta_less_significant += trial.beta.p_value > trial.theta.p_value;
    }
    if (!done.empty())
      claims.push_back({"Fig. 5: predictability differs too, but less significantly",
                        beta_better * 2 > done.size() && beta_less_significant * 2 > done.size(),
                        fmt::format("β* higher with FF-EXPD in {} of {} trials; its p-value above θ*'s in {} of {}",
                                    beta_better, done.size(), beta_less_significant, done.size())});
  } else if (which == "fig6") {
    every_trial("Fig. 6: FF-EXPD (β only) is significantly more explicable than FF in every trial", false, 0.05);
    every_trial("Fig. 6: FF-EXPD (β only) is significantly more predictable than FF in every trial", true, 0.05);
  } else if (which == "cost" && !t.all_base_len.empty()) {
    const auto test = paired_t_test(t.all_expd_len, t.all_base_len);
    const double increase = summarize(t.all_expd_len).mean / summarize(t.all_base_len).mean - 1;
    claims.push_back({"Plan cost: FF-EXPD's plans are longer than FF's in general",
                      test.mean_difference > 0 && test.p_value < 0.05,
                      fmt::format("{:+.2f} actions per plan ({:+.1f} %) over {} problems, paired t-test p = {}",
                                  test.mean_difference, 100 * increase, test.n, p_text(test.p_value))});
    claims.push_back({"Plan cost: the increase is slight, about 10 %", increase > 0.05 && increase < 0.15,
                      fmt::format("{:+.1f} % (\"about 10 %\" taken as 5–15 %; a threshold, no test)", 100 * increase)});
  } else if (which == "blocks" && !t.all_base_theta.empty()) {
    const auto test = paired_t_test(t.all_expd_theta, t.all_base_theta);
    claims.push_back({"Blocks: FF-EXPD is significantly more explicable than OPT (p < 0.001)",
                      test.mean_difference > 0 && test.p_value < 0.001,
                      fmt::format("θ* OPT {:.3f}, FF-EXPD {:.3f} (paper 0.78, 0.98) over {} problems; paired t-test p = {}",
                                  summarize(t.all_base_theta).mean, summarize(t.all_expd_theta).mean, test.n,
                                  p_text(test.p_value))});
  }
  return claims;
}

}  // namespace

// Sections: the table (synthesis_table), the plot, the claims.  options.max_baseline_theta keeps
// only problems whose baseline plan has a predicted θ below it (the paper keeps FF plans with
// predicted θ < 0.85).
std::string write_synthesis_report(const ReportContext& c) {
  const double keep_below = c.report.options.value("max_baseline_theta", 2.0);
  const std::string baseline_name = c.report.options.value("baseline", "FF");
  const std::string expd_name = c.report.options.value("expd", "FF-EXPD");
  const SynthesisTable t = synthesis_table(c, keep_below);
  std::string md = fmt::format(
      "Ground-truth θ* and β* of the plans {0} and {1} made for the same problems (mean ± sd), paired t-test p-values; "
      "problems kept: {2}.\n\n| trial | problems | θ* {0} | θ* {1} | p θ | β* {0} | β* {1} | p β | length {0} | "
      "length {1} | length change |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
      baseline_name, expd_name,
      keep_below <= 1 ? fmt::format("those whose {} plan has predicted θ < {}", baseline_name, keep_below) : "all");
  md += t.md;
  if (t.paired > 0)
    md += fmt::format("\n{}'s plan differs from {}'s on {} of {} problems (by length, cost or predicted labels).\n",
                      expd_name, baseline_name, t.differ, t.paired);
  c.write_csv(c.report.id + ".csv", t.csv);
  md += "\n" + c.plot(c.report.id, fmt::format("set title '{}'\nset xlabel 'trial'\nset ylabel 'ground truth'\n"
                                               "set yrange [0:1.05]\nset style data histograms\nset style fill solid 0.6\n"
                                               "set boxwidth 0.9\nplot '{}' using 3:xtic(1) lc rgb '#9ecae1' title 'θ* {}', "
                                               "'' using 5 lc rgb '#1f77b4' title 'θ* {}', '' using 8 lc rgb '#fdae6b' "
                                               "title 'β* {}', '' using 10 lc rgb '#e6550d' title 'β* {}'",
                                               gnuplot_text(c.report.title), c.report.id + ".csv", baseline_name,
                                               expd_name, baseline_name, expd_name));
  md += claims_markdown(synthesis_claims(c.report.options.value("claims", ""), t, baseline_name, expd_name));
  if (c.report.options.contains("paper")) md += "\n**Paper:** " + c.report.options["paper"].get<std::string>() + "\n";
  return md;
}

}  // namespace explica::pipelines
