#include "pipelines/stage_adapters/adapter_list.hpp"

#include "formats/record_file_reader.hpp"

namespace explica::pipelines {

std::vector<StageKindFactory> adapter_factories() {
  return {generate_stage_kind, solve_stage_kind, label_stage_kind, permute_stage_kind, featurize_stage_kind, train_stage_kind, score_stage_kind,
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

}  // namespace explica::pipelines
