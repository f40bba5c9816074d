#pragma once
// How a pipeline step consumes a cv step's choice (stages/cv.hpp): through an optional input role
// `selection` of record type CvResult, naming the cv step like any other input:
//
//   [[steps]]  id = "cv_ours"     stage = "cv"     inputs = { sequences = "train_features_ours" }
//   [[steps]]  id = "model_ours"  stage = "train"  inputs = { sequences = "train_features_ours", selection = "cv_ours" }
//
// train then trains with the selected candidate's c2 (and refuses sequences made with other
// templates than the candidate's); featurize featurizes with the selected template set.  An input
// rather than a parameter, so the runner orders the steps, and the cv output's content hash
// joins the run id: a new choice reruns what depends on it, an unchanged one restores nothing.
// Setting the same thing twice (a `c2` parameter beside a selection) is an error, not a silent
// override.
#include <optional>
#include <string>

#include "formats/records.hpp"
#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::pipelines {

inline constexpr const char* kSelectionRole = "selection";

// The selected CvResult of the run's `selection` input, or nullopt when the step has none.
// Throws cli::InputError when the input holds no (or several) selected records.
std::optional<formats::CvResult> read_selection(const StageRun& run, const std::string& stage);

}  // namespace explica::pipelines
