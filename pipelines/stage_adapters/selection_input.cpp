// Reads a cv step's choice for the steps that consume it (selection_input.hpp).
#include "pipelines/stage_adapters/selection_input.hpp"

#include "pipelines/endpoints/endpoint.hpp"
#include "stages/cv.hpp"

namespace explica::pipelines {

std::optional<formats::CvResult> read_selection(const StageRun& run, const std::string& stage) {
  if (!run.inputs.count(kSelectionRole)) return std::nullopt;
  const Endpoint& in = run.input(kSelectionRole);
  auto source = open_source<formats::CvResult>(in);
  std::vector<formats::CvResult> results;
  formats::CvResult r;
  while (source->next(r)) results.push_back(r);
  try {
    return stages::selected_candidate(results, in.to_string());
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(stage + ": selection " + e.what());
  }
}

}  // namespace explica::pipelines
