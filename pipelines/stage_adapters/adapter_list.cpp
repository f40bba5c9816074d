#include "pipelines/stage_adapters/adapter_list.hpp"

#include <filesystem>
#include <list>
#include <mutex>

#include "formats/record_file_reader.hpp"

namespace explica::pipelines {

std::vector<StageKindFactory> adapter_factories() {
  return {generate_stage_kind, import_problems_stage_kind, import_plans_stage_kind, solve_stage_kind, candidates_stage_kind,
          label_stage_kind, permute_stage_kind, featurize_stage_kind, train_stage_kind, cv_stage_kind, score_stage_kind,
          select_stage_kind, synthesize_stage_kind, select_for_labeling_stage_kind};
}

std::optional<std::uint64_t> expected_records(const Endpoint& input) {
  if (!input.is_file()) return std::nullopt;
  try {
    return formats::RecordFileReader::read_header_and_footer(input.location).second.record_count;
  } catch (const formats::RecordFileError&) {
    return std::nullopt;  // the stage's own read reports the defect
  }
}

std::shared_ptr<const ModelInput> load_model_input(const StageRun& run, const std::string& stage) {
  const Endpoint& model_in = run.input("model");
  if (!model_in.is_file()) throw cli::InputError(stage + " reads its model from a file");
  // The key: what identifies these bytes without reading them all (the end marker's hash covers
  // every byte before it; path, size and time catch a file replaced under the same name).
  std::string key;
  try {
    std::error_code error;
    const auto size = std::filesystem::file_size(model_in.location, error);
    const auto time = std::filesystem::last_write_time(model_in.location, error);
    if (!error)
      key = model_in.location + '\n' + std::to_string(size) + '\n' +
            std::to_string(time.time_since_epoch().count()) + '\n' +
            formats::RecordFileReader::read_header_and_footer(model_in.location).second.file_hash;
  } catch (const formats::RecordFileError&) {
    key.clear();  // load_model_file reports the defect
  }
  static std::mutex mutex;
  static std::list<std::pair<std::string, std::shared_ptr<const ModelInput>>> cache;  // most recent first
  constexpr std::size_t kCapacity = 4;
  if (!key.empty()) {
    const std::lock_guard lock(mutex);
    for (auto it = cache.begin(); it != cache.end(); ++it)
      if (it->first == key) {
        cache.splice(cache.begin(), cache, it);
        return cache.front().second;
      }
  }
  auto loaded = std::make_shared<const ModelInput>(load_model_file(model_in.location));
  if (!key.empty()) {
    const std::lock_guard lock(mutex);
    cache.emplace_front(key, loaded);
    if (cache.size() > kCapacity) cache.pop_back();
  }
  return loaded;
}

}  // namespace explica::pipelines
