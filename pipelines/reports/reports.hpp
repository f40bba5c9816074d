#pragma once
// Reports: after a pipeline's steps, each [[reports]] entry turns record outputs into a tidy CSV
// table, plots (PNG and SVG, drawn by gnuplot when it is installed) and a section of the run's
// page, out/NAME/report.md, which puts the paper's reported figures beside ours.
#include <filesystem>
#include <string>

#include "pipelines/runner/pipeline_definition.hpp"

namespace explica::pipelines {

// Throws cli::InputError for a report of an unknown kind: checked when the pipeline is loaded,
// before any step runs, not after the steps.
void check_report_kinds(const PipelineDefinition& pipeline);

// Writes every report of the pipeline; returns the path of the page.
std::filesystem::path write_reports(const PipelineDefinition& pipeline);

}  // namespace explica::pipelines
