#pragma once
// The stage adapters compiled into the runner, in the order `explica stages` lists them.  Each
// reads its parameters (refusing unknown ones), opens its endpoints and calls the pure stage.
#include <memory>
#include <vector>

#include "crf/model.hpp"
#include "planner/search/search.hpp"
#include "crf/trainer.hpp"
#include "pipelines/runner/progress.hpp"
#include "stages/domain_identity.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/stage_adapters/model_input.hpp"
#include "pipelines/stage_adapters/search_parameters.hpp"

namespace explica::pipelines {

using StageKindFactory = StageKind (*)();
std::vector<StageKindFactory> adapter_factories();

StageKind generate_stage_kind();
StageKind solve_stage_kind();
StageKind candidates_stage_kind();
StageKind label_stage_kind();
StageKind permute_stage_kind();
StageKind featurize_stage_kind();
StageKind train_stage_kind();
StageKind score_stage_kind();
StageKind select_stage_kind();
StageKind select_for_labeling_stage_kind();
StageKind synthesize_stage_kind();
StageKind cv_stage_kind();
StageKind import_problems_stage_kind();
StageKind import_plans_stage_kind();

// The output sink of a run, wrapped so that long stages show progress.
template <class R>
std::unique_ptr<formats::RecordSink<R>> progress_sink(const StageRun& run, const std::string& label,
                                                      std::optional<std::uint64_t> expected) {
  return std::make_unique<ProgressSink<R>>(open_sink<R>(run.output, run.header_parameters), label, expected);
}

// The model input of a step, loaded once per process for each model file: kept (a few, least
// recently used out) by the file's path, size, modification time and end-marker file hash, so a
// distributed worker running shard after shard with the same model (its copy kept by content
// hash, pipelines/distributed/worker_loop.cpp) parses it once, as a local run does.
std::shared_ptr<const ModelInput> load_model_input(const StageRun& run, const std::string& stage);
// (load_model_file, the same from a model file named on a command line: model_input.hpp.)

inline constexpr std::uint64_t kMaxFirstIndex = 1'000'000'000'000'000;  // 10^15
// The limits of search_parameters() as a step gave them (solve, candidates, synthesize).
planner::SearchLimits search_limits(StageParameters& parameters);
// The FF techniques of search_parameters() (goal_agenda, added_goal_deletion: solve, synthesize).
planner::FfTechniques ff_techniques(StageParameters& parameters);
// The CRF trainer options (train, explica train/cv), shared by stage and flags
// (shared_parameters.cpp); the search tables are search_parameters.hpp's.
std::vector<ParameterSpec> trainer_parameters();
// Sets one CRF trainer option from text (crf::set_trainer_option's names) after the train
// stage's table checked the value (type, range, nan); `where` starts the message of the
// cli::InputError it throws ("option -p, parameter 'c2' = -1: must be ...").
void set_checked_trainer_option(crf::TrainerOptions& options, const std::string& name, const std::string& value,
                                const std::string& where);

// A tasks file's text (stages/task_set.hpp), checked: cli::InputError "FILE:LINE: ..." when it
// does not parse or cannot be read.  The label stage's tasks_file, `labels import --tasks`,
// `explica serve --tasks`.
std::string read_tasks_file(const std::string& path);

// A choice list parameter's value ("expd,oracle,rand") as its items, empty items dropped.
std::vector<std::string> comma_list(const std::string& text);

// Record count of a file input, for progress (nullopt for a stream).
std::optional<std::uint64_t> expected_records(const Endpoint& input);

}  // namespace explica::pipelines
