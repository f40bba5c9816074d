#pragma once
// One function per report kind; each returns its Markdown section and writes its CSV and plots.
#include <filesystem>
#include <string>

#include "pipelines/runner/pipeline_definition.hpp"

namespace explica::pipelines {

struct ReportContext {
  const PipelineDefinition& pipeline;
  const ReportDefinition& report;
  std::filesystem::path directory;  // out/NAME/report

  std::filesystem::path input_path(const std::string& step_id) const;
  void write_csv(const std::string& name, const std::string& text) const;
  // Draws `name`.png and `name`.svg with gnuplot; returns the Markdown that shows it.
  std::string plot(const std::string& name, const std::string& gnuplot_body) const;
};

// Per input: plans, mean predicted and ground-truth θ and β, plan length.
std::string write_summary_report(const ReportContext& context);
// Fig. 3: θ_CRF/θ* and β_CRF/β* per level (inputs "SERIES/LEVEL" or "LEVEL").
std::string write_prediction_ratio_report(const ReportContext& context);

// Fig. 4: the ground truth of the plan EXPD-, RAND- and ORACLE-SELECT chose (inputs "theta/LEVEL",
// "beta/LEVEL": Selection records), with paired t-tests.
std::string write_selection_report(const ReportContext& context);
// Figs. 5, 6, the plan-length table and the blocks study: baseline vs FF-EXPD plans of the same
// problems (inputs "baseline/TRIAL", "expd/TRIAL": Score records), with paired t-tests.
std::string write_synthesis_report(const ReportContext& context);

// A panel's agreement (inputs: LabeledPlan steps labeled by a panel): Fleiss' κ, disagreement.
std::string write_agreement_report(const ReportContext& context);
// The noise pipeline: Fig. 3's ratio and Fig. 4's EXPD/ORACLE as label noise grows (inputs
// "scores/FEATURES/NOISE" = Score steps, "theta/FEATURES/NOISE", "beta/FEATURES/NOISE" = Selection).
std::string write_noise_report(const ReportContext& context);

// The run's Markdown page as one HTML page; the pictures it links are inlined as SVG when they
// exist, else the page says they were not drawn (reports/report_html.cpp).
std::string markdown_page_to_html(const std::string& markdown, const std::filesystem::path& page_directory,
                                  const std::string& title);
// What cv steps compared and chose (inputs: CvResult steps, and optionally the CrfModel steps
// trained from them, whose c2 is read off the model files); report_model_selection.cpp.
std::string write_model_selection_report(const ReportContext& context);
// Multi-label actions: the share of ∅, one-task and set labels in LabeledPlan (truth) or Score
// (predicted) inputs, and the most frequent sets; report_label_sets.cpp.
std::string write_label_sets_report(const ReportContext& context);
// Labels needed to reach a target error, uncertainty order against random (inputs "DOMAIN":
// select_for_labeling steps, LabelBudgetPoint records); report_label_budget.cpp.
std::string write_label_budget_report(const ReportContext& context);

}  // namespace explica::pipelines
