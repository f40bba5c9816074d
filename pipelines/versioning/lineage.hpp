#pragma once
// Lineage: what made a file.  Every record file the runner writes carries in its header the
// identity it was made from (pipeline, step, run id, stage and version, parameters, the content
// hashes of its inputs).  made_by() reads that from one file (`explica records stat`);
// lineage() walks a pipeline's step up through its inputs to the committed ones (files the
// pipeline reads, and steps without inputs), checking at each level that the input file there
// now still has the content hash the output was made from (`explica lineage`).
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pipelines/runner/pipeline_definition.hpp"

namespace explica::pipelines::versioning {

struct MadeBy {
  std::string pipeline, step, run_id, stage;
  int stage_version = 0;
  std::map<std::string, std::string> inputs;  // role -> content hash
  std::string parameters;                     // identity parameters (JSON)
};

// From a record file's header parameters; nullopt when it names no run (an `explica stage` or a
// non-pipeline file).
std::optional<MadeBy> made_by(const std::string& header_parameters);

// One line a level, indented two spaces per level.
std::vector<std::string> lineage(const PipelineDefinition& pipeline, const std::string& step);

}  // namespace explica::pipelines::versioning
