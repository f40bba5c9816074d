// The label-budget report (pipelines/label-budget.toml): how many labeled actions each order of
// labeling (uncertainty, random; stages/select_for_labeling.hpp) needs to reach a target error,
// per domain.  Inputs "DOMAIN" = a select_for_labeling step (LabelBudgetPoint records).
// Options: target (0.10: the target error is the error of the model trained on the whole pool,
// "all", times 1 + target, per repetition) and goal (0.5: the share of random's labels the
// uncertainty order should need at most).
//
// Decisions where the issue is silent:
//  - Labels needed = the labeled actions of the first round from which the error stays at or
//    below the target in every later round: the curves are noisy (a plan-level θ over a hundred
//    test plans moves by a few hundredths from round to round), and a curve that dips under the
//    target once and comes back up has not reached it.  The first round at or below it (the
//    optimistic reading) is in the CSV beside it.  A repetition that does not end at or below the
//    target (max_rounds cut the loop short) counts the whole pool's actions, a lower bound, and
//    the table says how many did not reach it.
//  - "Uncertainty beats random": the paired t-test over repetitions of the labels needed is
//    significant (p < 0.05) with uncertainty lower.  The goal (at most half) holds when that is
//    so and the mean labels needed by uncertainty is at most `goal` x random's.
//  - Tagging accuracy is reported as a curve and as labels needed for its error (1 − accuracy);
//    the goal is checked on the θ and β errors, the figures the paper's uses read.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/reports/report_claims.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/evaluate/statistics.hpp"
#include "stages/select_for_labeling.hpp"

namespace explica::pipelines {
namespace {

using stages::LabelBudgetPoint;
using stages::evaluate::paired_t_test;
using stages::evaluate::summarize;

struct Metric {
  const char* name;   // CSV and claim text
  const char* label;  // table
  double (*of)(const LabelBudgetPoint&);
};

const Metric kMetrics[] = {
    {"theta_error", "|θ_CRF − θ*|", [](const LabelBudgetPoint& p) { return p.theta_error; }},
    {"beta_error", "|β_CRF − β*|", [](const LabelBudgetPoint& p) { return p.beta_error; }},
    {"tagging_error", "tagging error (1 − accuracy)", [](const LabelBudgetPoint& p) { return 1 - p.accuracy; }},
};

// One domain's points: strategy -> repetition -> rounds; the "all" point per repetition.
struct Domain {
  std::map<std::string, std::map<std::uint32_t, std::vector<LabelBudgetPoint>>> curves;
  std::map<std::uint32_t, LabelBudgetPoint> all;
  std::string templates, labels_from, measure;
  double density_beta = 0;
  std::uint64_t pool_plans = 0, pool_actions = 0, test_plans = 0;
};

Domain read_domain(const ReportContext& c, const std::string& step) {
  Domain d;
  formats::RecordFileSource<LabelBudgetPoint> source(c.input_path(step));
  LabelBudgetPoint p;
  while (source.next(p)) {
    d.templates = p.templates;
    d.labels_from = p.labels_from;
    d.pool_plans = p.pool_plans;
    d.pool_actions = p.pool_actions;
    d.test_plans = p.test_plans;
    if (p.strategy == "uncertainty") {
      d.measure = p.measure;
      d.density_beta = p.density_beta;
    }
    if (p.strategy == "all") d.all[p.repetition] = p;
    else d.curves[p.strategy][p.repetition].push_back(p);
  }
  return d;
}

// Labels needed per repetition (labeled actions), and how many repetitions reached the target.
struct Needed {
  std::vector<double> actions;        // from which it stays at or below the target
  std::vector<double> first_actions;  // the first round at or below it
  std::size_t reached = 0;
};

Needed labels_needed(const Domain& d, const std::string& strategy, const Metric& m, double target) {
  Needed n;
  const auto it = d.curves.find(strategy);
  if (it == d.curves.end()) return n;
  for (const auto& [repetition, rounds] : it->second) {
    const auto all = d.all.find(repetition);
    if (all == d.all.end() || std::isnan(m.of(all->second))) continue;
    const double goal = (1 + target) * m.of(all->second);
    double needed = static_cast<double>(d.pool_actions), first = needed;
    bool reached = false;
    for (auto p = rounds.rbegin(); p != rounds.rend() && m.of(*p) <= goal; ++p) {
      needed = static_cast<double>(p->labeled_actions);
      reached = true;
    }
    for (const auto& p : rounds)
      if (m.of(p) <= goal) {
        first = static_cast<double>(p.labeled_actions);
        break;
      }
    n.actions.push_back(needed);
    n.first_actions.push_back(first);
    n.reached += reached;
  }
  return n;
}

// Mean over repetitions per round: labeled actions, each metric (mean, sd).
std::string curve_csv(const Domain& d, const std::string& strategy) {
  std::string csv = "round,labeled_plans,labeled_actions,theta_error,theta_error_sd,beta_error,beta_error_sd,accuracy,accuracy_sd\n";
  const auto& reps = d.curves.at(strategy);
  std::size_t rounds = 0;
  for (const auto& [r, points] : reps) rounds = std::max(rounds, points.size());
  for (std::size_t k = 0; k < rounds; ++k) {
    std::vector<double> plans, actions, theta, beta, accuracy;
    for (const auto& [r, points] : reps) {
      if (k >= points.size()) continue;
      plans.push_back(static_cast<double>(points[k].labeled_plans));
      actions.push_back(static_cast<double>(points[k].labeled_actions));
      theta.push_back(points[k].theta_error);
      beta.push_back(points[k].beta_error);
      accuracy.push_back(points[k].accuracy);
    }
    const auto t = summarize(theta), b = summarize(beta), a = summarize(accuracy);
    csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", k, summarize(plans).mean, summarize(actions).mean, t.mean, t.sd,
                       b.mean, b.sd, a.mean, a.sd);
  }
  return csv;
}

std::string mean_sd(const std::vector<double>& v, int digits = 0) {
  const auto s = summarize(v);
  if (s.n == 0) return "–";
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, digits, s.sd, digits);
}

std::string list(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ", ") + fmt::format("{:.0f}", x);
  return out;
}

// The plots of one domain: θ and β error, and tagging accuracy, against labeled actions.
std::string domain_plots(const ReportContext& c, const std::string& domain, const Domain& d, double target) {
  std::string md;
  const char* colours[] = {"#d62728", "#1f77b4"};
  std::string error_plot = fmt::format(
      "set title '{}: prediction error against labeled actions (mean over repetitions)'\n"
      "set xlabel 'labeled actions (a_0 included)'\nset ylabel 'mean error on the test plans'\nset yrange [0:*]\nplot ",
      gnuplot_text(domain));
  std::string accuracy_plot = fmt::format(
      "set title '{}: tagging accuracy against labeled actions (mean over repetitions)'\n"
      "set xlabel 'labeled actions (a_0 included)'\nset ylabel 'token accuracy on the test plans'\nset yrange [0:1]\nplot ",
      gnuplot_text(domain));
  int k = 0;
  bool has_beta = false;
  for (const auto& [strategy, reps] : d.curves) {
    const std::string data = c.report.id + "-" + domain + "-" + strategy + ".csv";
    c.write_csv(data, curve_csv(d, strategy));
    for (const auto& [r, points] : reps)
      for (const auto& p : points) has_beta = has_beta || !std::isnan(p.beta_error);
    const char* colour = colours[k % 2];
    error_plot += fmt::format("{}'{}' using 3:4 with linespoints lw 2 pt 7 lc rgb '{}' title 'θ error, {}'", k ? ", " : "",
                              data, colour, strategy);
    if (has_beta)
      error_plot += fmt::format(", '{}' using 3:6 with linespoints lw 2 pt 6 dt 2 lc rgb '{}' title 'β error, {}'", data,
                                colour, strategy);
    accuracy_plot += fmt::format("{}'{}' using 3:8 with linespoints lw 2 pt 7 lc rgb '{}' title '{}'", k ? ", " : "", data,
                                 colour, strategy);
    ++k;
  }
  std::vector<double> theta_target;
  for (const auto& [r, p] : d.all) theta_target.push_back((1 + target) * p.theta_error);
  if (!theta_target.empty())
    error_plot += fmt::format(", {} with lines lc 'black' dt 3 title 'target θ error (all labels + {:.0f} %)'",
                              summarize(theta_target).mean, 100 * target);
  md += c.plot(c.report.id + "-" + domain + "-error", error_plot);
  md += c.plot(c.report.id + "-" + domain + "-accuracy", accuracy_plot);
  return md;
}

}  // namespace

std::string write_label_budget_report(const ReportContext& c) {
  const double target = c.report.options.value("target", 0.10);
  const double goal = c.report.options.value("goal", 0.5);
  std::string md = fmt::format(
      "A simulated labeling study (stage select_for_labeling): from a seed set of random plans, rounds of \"train, "
      "pick the plans the model is least sure of, reveal their labels, retrain\" (uncertainty, the order of `explica "
      "serve --order uncertainty`) against plans in random order, on the same labels and seed sets, paired over "
      "repetitions.  **Target** error: that of the model trained on the whole pool (\"all\"), + {:.0f} %, per "
      "repetition; **labels needed**: the labeled actions (a_0 included) from which the error stays at or below it "
      "(the first round at or below it, an optimistic reading of a noisy curve, is in the CSV), mean ± sd over "
      "repetitions; p: paired t-test over repetitions, uncertainty vs random.\n\n",
      100 * target);
  std::string csv =
      "domain,metric,strategy,repetitions,reached,labels_needed_mean,labels_needed_sd,first_below_mean,first_below_sd,"
      "target_mean\n";
  std::vector<Claim> claims;
  for (const auto& [domain, step] : c.report.inputs) {
    const Domain d = read_domain(c, step);
    if (d.all.empty() || d.curves.empty())
      throw cli::InputError("report " + c.report.id + ": input " + domain + " (" + step +
                            ") has no \"all\" points or no strategy curves: not a select_for_labeling output");
    md += fmt::format("### {}\n\n{} plans to choose from ({} actions), {} test plans; features `{}`; a chosen plan "
                      "reveals {}; uncertainty φ = {}, density β = {}.\n\n",
                      domain, d.pool_plans, d.pool_actions, d.test_plans, d.templates,
                      d.labels_from == "annotator" ? "one panel annotator's labels" : "its record's labels",
                      d.measure.empty() ? "–" : d.measure, number_text(d.density_beta, 2));
    if (d.templates.find("optimal_progress") != std::string::npos || d.templates.find("targets") != std::string::npos)
      md += "**By construction:** these templates compute the exact labeler's rule from the task "
            "(optimal_progress, targets), so any order learns it from a few plans; a difference between the orders "
            "here says little about people.\n\n";
    md += "| metric | target (mean) | uncertainty: labels needed | reached | random: labels needed | reached | "
          "uncertainty / random | p |\n|---|---|---|---|---|---|---|---|\n";
    for (const Metric& m : kMetrics) {
      std::vector<double> targets;
      for (const auto& [r, p] : d.all)
        if (!std::isnan(m.of(p))) targets.push_back((1 + target) * m.of(p));
      if (targets.empty()) continue;  // β under the current-only scheme
      const Needed u = labels_needed(d, "uncertainty", m, target), r = labels_needed(d, "random", m, target);
      for (const auto& [name, n] : {std::pair<const char*, const Needed*>{"uncertainty", &u}, {"random", &r}}) {
        if (n->actions.empty()) continue;
        const auto s = summarize(n->actions), f = summarize(n->first_actions);
        csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", domain, m.name, name, s.n, n->reached, s.mean, s.sd, f.mean,
                           f.sd, summarize(targets).mean);
      }
      if (u.actions.empty() || r.actions.empty()) continue;
      const auto t = paired_t_test(u.actions, r.actions);
      const double ratio = summarize(u.actions).mean / summarize(r.actions).mean;
      md += fmt::format("| {} | {} | {} | {} of {} | {} | {} of {} | {} | {} |\n", m.label,
                        number_text(summarize(targets).mean), mean_sd(u.actions), u.reached, u.actions.size(),
                        mean_sd(r.actions), r.reached, r.actions.size(), number_text(ratio, 2), p_text(t.p_value));
      const std::optional<bool> beats =
          t.n >= 2 ? std::optional<bool>(t.mean_difference < 0 && t.p_value < 0.05) : std::nullopt;
      const std::string evidence =
          fmt::format("labeled actions to reach the target {}: uncertainty {} (per repetition {}), random {} ({}); "
                      "uncertainty / random = {}; paired t-test over {} repetitions p = {}",
                      m.label, mean_sd(u.actions), list(u.actions), mean_sd(r.actions), list(r.actions),
                      number_text(ratio, 2), t.n, p_text(t.p_value));
      claims.push_back({fmt::format("{}: uncertainty order reaches the target {} with fewer labels than random order",
                                    domain, m.label),
                        beats, evidence});
      if (m.of != kMetrics[2].of)
        claims.push_back(
            {fmt::format("{}: the goal — the target {} with at most {:.0f} % of the labels random order needs", domain,
                         m.label, 100 * goal),
             beats ? std::optional<bool>(*beats && ratio <= goal) : std::nullopt,
             fmt::format("uncertainty / random = {} (goal ≤ {}); {}", number_text(ratio, 2), number_text(goal, 2),
                         beats && *beats ? "the difference is significant" : "the difference is not significant")});
    }
    md += "\n" + domain_plots(c, domain, d, target) + "\n";
  }
  c.write_csv(c.report.id + ".csv", csv);
  md += claims_markdown(claims, "Beyond the paper, checked on this run");
  md += "\nThe paper labels every plan it trains on and measures no labeling budget; this is explica's own question "
        "(issue 37).\n";
  return md;
}

}  // namespace explica::pipelines
