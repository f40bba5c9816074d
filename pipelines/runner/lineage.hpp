#pragma once
// Lineage: what made a file.  Every record file the runner writes carries in its header the
// identity it was made from (pipeline, step, run id, stage and version, parameters, the content
// hashes of its inputs).  made_by() reads that from one file (`explica records stat`);
// lineage() walks a pipeline's step up through its inputs to the committed ones (files the
// pipeline reads, and steps without inputs), checking at each level that the input file there
// now still has the content hash the output was made from (`explica lineage`).
// It stands in runner/ (its namespace is still versioning's) because it walks a pipeline
// definition: versioning/ below it knows no pipelines.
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

// `explica records stat --json` of one file (and the Python module's explica.header): path, record
// type, schema version and hash, writer, record count, payload bytes, content hash, the header's
// parameters as JSON and, for a pipeline's output, made_by (pipeline, step, run id, stage, inputs).
// Reads the header and end marker only; throws formats::RecordFileError.
nlohmann::ordered_json describe_record_file(const std::filesystem::path& path);

// One line a level, indented two spaces per level.
std::vector<std::string> lineage(const PipelineDefinition& pipeline, const std::string& step);

}  // namespace explica::pipelines::versioning
