// The model-selection section of a report (kind "model_selection"): what each cv step compared
// and chose (CvResult records, stages/cv.hpp), so a reader sees the c2 and template set the
// models were trained with, and how close the runners-up came.  Inputs: cv steps, and
// optionally the train steps that consumed them (CrfModel files), whose c2 and selection the
// section prints as the model files record them, so the claim "trained with the choice" is read
// off the models, not assumed.
#include <fmt/core.h>

#include <cmath>
#include <vector>

#include "crf/model_file.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/cv.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {
namespace {

std::string shown(const formats::MeanSd& m) {
  return std::isfinite(m.mean) ? fmt::format("{:.3f} ± {:.3f}", m.mean, m.sd) : "–";
}

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }

const formats::MeanSd& criterion_figure(const formats::CvResult& r) {
  return r.criterion == "theta_error" ? r.theta_error : r.criterion == "beta_error" ? r.beta_error : r.accuracy;
}

}  // namespace

std::string write_model_selection_report(const ReportContext& c) {
  std::string csv =
      "input,candidate,templates,c2,label_scheme,folds,groups,sequences,accuracy_mean,accuracy_sd,"
      "current_accuracy_mean,current_accuracy_sd,theta_error_mean,theta_error_sd,beta_error_mean,beta_error_sd,"
      "criterion,selected\n";
  std::string chosen, table =
      "| input | candidate | token accuracy | current-label accuracy | abs(θ_CRF − θ*) | abs(β_CRF − β*) | chosen |\n"
      "|---|---|---|---|---|---|---|\n";
  std::string folds_note;
  std::string models;
  for (const auto& [label, step] : c.report.inputs) {
    const auto path = c.input_path(step);
    if (formats::RecordFileReader::read_header_and_footer(path).first.record_type != "CvResult") {
      std::vector<formats::KeyValue> training;
      crf::load_model(path, &training);
      models += fmt::format("- model **{}** was trained with c2 = {} on the {} templates{}.\n", label,
                            stages::provenance_value(training, "c2", "?"),
                            stages::templates_name(stages::provenance_value(training, "templates", "?")),
                            training.empty() ? "" : fmt::format(" (selection: {})",
                                                                stages::provenance_value(training, "selection", "none")));
      continue;
    }
    formats::RecordFileSource<formats::CvResult> source(path);
    formats::CvResult r;
    while (source.next(r)) {
      csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", label, r.candidate, '"' + r.templates + '"',
                         r.c2, r.label_scheme, r.folds, r.groups, r.sequences, csv_number(r.accuracy.mean),
                         csv_number(r.accuracy.sd), csv_number(r.current_accuracy.mean),
                         csv_number(r.current_accuracy.sd), csv_number(r.theta_error.mean),
                         csv_number(r.theta_error.sd), csv_number(r.beta_error.mean), csv_number(r.beta_error.sd),
                         r.criterion, r.selected ? 1 : 0);
      table += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", label, r.candidate, shown(r.accuracy),
                           shown(r.current_accuracy), shown(r.theta_error), shown(r.beta_error),
                           r.selected ? "**yes**" : "");
      if (r.selected)
        chosen += fmt::format("- **{}**: CV chose **c2 = {}** with the {} templates (best mean {}: {}).\n", label,
                              fmt::format("{}", r.c2), stages::templates_name(r.templates),
                              r.criterion, shown(criterion_figure(r)));
      if (folds_note.empty())
        folds_note = fmt::format("{}-fold cross-validation on the training corpus ({} plans from {} source problems), "
                                 "folds grouped by source problem so that no renamed copy of a problem is tested by a "
                                 "model that trained on it (fold seed {}).",
                                 r.folds, r.sequences, r.groups, r.seed);
    }
  }
  c.write_csv(c.report.id + ".csv", csv);
  return folds_note + "\n\n" + chosen + models + "\n" + table +
         "\nMean ± sd over the folds. Choice: the best mean by the criterion; equal means go to the larger c2.\n";
}

}  // namespace explica::pipelines
