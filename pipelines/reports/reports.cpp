#include "pipelines/reports/reports.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "formats/dataset_manifest.hpp"
#include "formats/output_files.hpp"

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/reports/report_kinds.hpp"

namespace explica::pipelines {
namespace fs = std::filesystem;

namespace {

using ReportWriter = std::function<std::string(const ReportContext&)>;

const std::map<std::string, ReportWriter>& report_kinds() {
  static const std::map<std::string, ReportWriter> kinds = {
      {"summary", write_summary_report},
      {"prediction_ratio", write_prediction_ratio_report},
      {"selection", write_selection_report},
      {"synthesis", write_synthesis_report},
      {"agreement", write_agreement_report},
      {"noise", write_noise_report},
      {"model_selection", write_model_selection_report},
      {"label_sets", write_label_sets_report},
      {"label_budget", write_label_budget_report},
  };
  return kinds;
}

}  // namespace

fs::path ReportContext::input_path(const std::string& step_id) const {
  const StepDefinition* step = pipeline.find(step_id);
  if (!step) throw cli::InputError("report " + report.id + ": no step " + step_id);
  return pipeline.output_dir / step->output;
}

void ReportContext::write_csv(const std::string& name, const std::string& text) const {
  formats::replace_file(directory / name, text);
}

// The script names its data and its pictures by file name only and gnuplot runs in the report
// folder, so a reader can rerun `gnuplot NAME.gp` there, wherever the output folder went.
std::string ReportContext::plot(const std::string& name, const std::string& gnuplot_body) const {
  const std::string script_path = (directory / (name + ".gp")).string();
  std::ostringstream script;
  script << "# " << report.title << " — run from this folder: gnuplot " << name << ".gp\n"
         << "set datafile separator ','\nset datafile columnheaders\nset key outside right top\nset grid\n"
         << "set terminal pngcairo enhanced size 900,540 font 'sans,11'\nset output '" << name << ".png'\n"
         << gnuplot_body << "\nset terminal svg enhanced size 900,540 font 'sans,11'\nset output '" << name
         << ".svg'\nreplot\n";
  formats::replace_file(script_path, script.str());
  const std::string command = "cd '" + directory.string() + "' && gnuplot " + name + ".gp 2>" + name + ".gnuplot.log";
  if (std::system(("command -v gnuplot >/dev/null 2>&1 && " + command).c_str()) != 0) {
    fmt::print(stderr, "[{}] no plot: gnuplot missing or failed (see {}.gnuplot.log)\n", report.id, name);
    return "_(plot not drawn: gnuplot is missing or failed)_\n";
  }
  return fmt::format("![{0}](report/{1}.png)  ([SVG](report/{1}.svg))\n", report.title, name);
}

void check_report_kinds(const PipelineDefinition& pipeline) {
  for (const auto& report : pipeline.reports)
    if (!report_kinds().count(report.kind)) {
      std::string known;
      for (const auto& [name, writer] : report_kinds()) known += (known.empty() ? "" : ", ") + name;
      throw cli::InputError(pipeline.source.string() + ": report " + report.id + ": unknown kind '" + report.kind +
                            "' (known: " + known + ")");
    }
}

namespace {

// What the run was made from (issue 31): the settings and every file its steps read, with the
// content hashes that joined their run ids (from the manifest the run just saved).
std::string provenance_section(const PipelineDefinition& pipeline) {
  std::ostringstream md;
  md << "## Provenance\n\nPipeline file `" << pipeline.source.string() << "`";
  if (pipeline.settings.empty()) {
    md << ", with its own settings (no `--set`).\n\n";
  } else {
    md << ", with these settings (saved in `" << kSettingsFileName << "`; `--set-file` repeats them):\n\n";
    for (const auto& s : pipeline.settings) md << "- `--set " << s << "`\n";
    md << "\n";
  }
  formats::DatasetManifest manifest;
  try {
    manifest = formats::DatasetManifest::load(pipeline.output_dir / "manifest.json");
  } catch (const std::exception&) {
    return md.str();  // the run's own manifest: status reports a damaged one
  }
  if (manifest.files.empty()) return md.str();
  md << "Files the steps read (content hash, the one in the step's run id):\n\n| step | parameter | file | content hash |\n|---|---|---|---|\n";
  for (const auto& f : manifest.files)
    md << "| " << f.step << " | " << f.parameter << " | `" << f.path << "` | `" << f.content_hash << "` |\n";
  md << "\n";
  return md.str();
}

}  // namespace

fs::path write_reports(const PipelineDefinition& pipeline) {
  const fs::path page = pipeline.output_dir / pipeline.report_page;
  if (pipeline.reports.empty()) return {};
  const fs::path directory = pipeline.output_dir / "report";
  fs::create_directories(directory);
  std::ostringstream md;
  md << "# " << pipeline.name << "\n\n" << pipeline.description << "\n\n"
     << "Made by `explica run " << pipeline.source.string() << "`; every table below is a CSV in `report/`.\n\n";
  for (const auto& report : pipeline.reports) {
    const auto it = report_kinds().find(report.kind);
    if (it == report_kinds().end()) throw cli::InputError("report " + report.id + ": unknown kind '" + report.kind + "'");
    fmt::print(stderr, "[report {}] {}\n", report.id, report.title);
    md << "## " << report.title << "\n\n" << it->second(ReportContext{pipeline, report, directory}) << "\n";
  }
  md << provenance_section(pipeline);
  formats::replace_file(page, md.str());
  // The same page as HTML beside it, figures inlined (reports/report_html.cpp).
  fs::path html_page = page;
  html_page.replace_extension(".html");
  formats::replace_file(html_page, markdown_page_to_html(md.str(), pipeline.output_dir, pipeline.name));
  fmt::print(stderr, "report: {} (and {})\n", page.string(), html_page.filename().string());
  return page;
}

}  // namespace explica::pipelines
