// The agreement of a simulated annotator panel (stages/label_panel.hpp) on the plans it labeled:
// Fleiss' κ on the current labels, the next labels and the pairs, the share of actions on which
// the annotators do not all agree, and each annotator's mean θ and β — how far apart the
// simulated people are, which bounds how well any model of "the" human can do.
#include <fmt/core.h>

#include <set>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/reports/report_claims.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/measures/panel_truth.hpp"

namespace explica::pipelines {

std::string write_agreement_report(const ReportContext& c) {
  std::string csv = "input,plans,annotators,actions,kappa_current,kappa_next,kappa_pair,disagreement";
  std::string md =
      "Agreement within the panel of simulated annotators, over the actions a_1..a_N of the plans it labeled (Fleiss' "
      "κ: 1 = full agreement, 0 = as often as chance; *disagree* = share of actions whose (current, next) labels are "
      "not the same for every annotator).\n\n"
      "| input | plans | annotators | κ current | κ next | κ pair | disagree | θ per annotator | β per annotator |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  std::string rows;
  std::size_t most_annotators = 0;
  for (const auto& [label, step] : c.report.inputs) {
    formats::RecordFileSource<formats::LabeledPlan> source(c.input_path(step));
    formats::LabeledPlan lp;
    stages::measures::PanelAgreement agreement;
    std::set<std::string> seen;  // a panel's "each" output holds every plan once per annotator
    std::vector<double> theta, beta;
    std::size_t annotators = 0;
    while (source.next(lp)) {
      if (!seen.insert(lp.plan.plan_id).second) continue;
      const auto panel = stages::measures::panel_labels_of(lp.plan.problem);
      if (panel.empty()) continue;
      annotators = panel.size();
      theta.resize(annotators);
      beta.resize(annotators);
      for (std::size_t k = 0; k < annotators; ++k) {
        theta[k] += stages::measures::explicability(panel[k]);
        beta[k] += stages::measures::predictability(panel[k]);
      }
      agreement.add(panel);
    }
    most_annotators = std::max(most_annotators, annotators);
    std::string per_theta, per_beta;
    for (std::size_t k = 0; k < annotators; ++k) {
      per_theta += (k ? " / " : "") + number_text(theta[k] / double(agreement.plans));
      per_beta += (k ? " / " : "") + number_text(beta[k] / double(agreement.plans));
    }
    if (annotators == 0) {
      md += fmt::format("| {} | {} | 1 (exact labeler) | – | – | – | – | – | – |\n", label, seen.size());
      rows += fmt::format("{},{},1,,,,,\n", label, seen.size());
      continue;
    }
    rows += fmt::format("{},{},{},{},{},{},{},{}\n", label, agreement.plans, annotators, agreement.pair.subjects(),
                        agreement.current.kappa(), agreement.next.kappa(), agreement.pair.kappa(),
                        agreement.pair.disagreement());
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {:.1f} % | {} | {} |\n", label, agreement.plans, annotators,
                      number_text(agreement.current.kappa()), number_text(agreement.next.kappa()),
                      number_text(agreement.pair.kappa()), 100 * agreement.pair.disagreement(), per_theta, per_beta);
  }
  c.write_csv(c.report.id + ".csv", csv + "\n" + rows);
  if (most_annotators == 0)
    md += "\nNo panel labeled these plans: the exact labeler is one idealized person, nothing to agree on.\n";
  if (c.report.options.contains("panel")) md += "\n**Panel:** " + c.report.options["panel"].get<std::string>() + "\n";
  return md;
}

}  // namespace explica::pipelines
