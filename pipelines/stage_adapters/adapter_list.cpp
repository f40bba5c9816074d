#include "pipelines/stage_adapters/adapter_list.hpp"

#include "crf/model_file.hpp"
#include "formats/record_file_reader.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {

std::vector<StageKindFactory> adapter_factories() {
  return {generate_stage_kind, solve_stage_kind, label_stage_kind, permute_stage_kind, featurize_stage_kind, train_stage_kind, cv_stage_kind, score_stage_kind,
          select_stage_kind, synthesize_stage_kind};
}

std::optional<std::uint64_t> expected_records(const Endpoint& input) {
  if (!input.is_file()) return std::nullopt;
  try {
    return formats::RecordFileReader::read_header_and_footer(input.location).second.record_count;
  } catch (const formats::RecordFileError&) {
    return std::nullopt;  // the stage's own read reports the defect
  }
}

ModelInput load_model_input(const StageRun& run, const std::string& stage) {
  const Endpoint& model_in = run.input("model");
  if (!model_in.is_file()) throw cli::InputError(stage + " reads its model from a file");
  return load_model_file(model_in.location);
}

ModelInput load_model_file(const std::string& path) {
  std::vector<formats::KeyValue> training;
  ModelInput m;
  m.model = crf::load_model(path, &training);
  try {
    m.templates = stages::FeatureTemplates::parse(stages::provenance_value(training, "templates", "paper"));
    m.scheme = stages::parse_label_scheme(stages::provenance_value(training, "label_scheme", "pair"));
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(path + ": " + e.what());
  }
  m.id = formats::RecordFileReader::read_header_and_footer(path).second.content_hash;
  return m;
}

}  // namespace explica::pipelines
