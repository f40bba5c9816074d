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

// A stage's model input: the CRF and how its training sequences were made (templates, label
// scheme), which scoring and FF-EXPD must repeat; `id` is the model file's content hash.
struct ModelInput {
  crf::Model model;
  stages::FeatureTemplates templates;
  stages::LabelScheme scheme = stages::LabelScheme::Pair;
  std::string id;
  std::string path;                               // the file, for messages
  std::vector<stages::DomainIdentity> domains;   // what it was trained on (empty: not recorded)
  std::vector<formats::KeyValue> training;  // the file's training list: trainer options, provenance
};
// Refuses a model trained on another domain (stages/domain_identity.hpp): cli::InputError (exit
// 2) "MODEL: the model was trained on domain 'rover', this is domain 'gripper' (OVERRIDE to use
// it anyway, for domains that share predicates)", unless `allow_other_domain`; `override_hint`
// names the flag or parameter of the caller.  A model that records no domain, and a same domain
// with another file text, get a warning on stderr.  Each message is printed once per process.
void check_model_domain(const ModelInput& model, const stages::DomainIdentity& given, bool allow_other_domain,
                        const std::string& override_hint);
// The same for a domain given as PDDL text (a record's domain_pddl).
void check_model_domain(const ModelInput& model, const std::string& domain_pddl, const std::string& source,
                        bool allow_other_domain, const std::string& override_hint);
// A source that checks the domain of every record's problem (cached by text) before passing it
// on: the score and synthesize stages' inputs.  `problem_of` maps a record to its Problem.
template <class R, class ProblemOf>
class ModelDomainCheckedSource final : public formats::RecordSource<R> {
 public:
  ModelDomainCheckedSource(formats::RecordSource<R>& inner, const ModelInput& model, bool allow, std::string hint,
                           ProblemOf problem_of)
      : inner_(inner), model_(model), allow_(allow), hint_(std::move(hint)), problem_of_(problem_of) {}
  bool next(R& record) override {
    if (!inner_.next(record)) return false;
    const formats::Problem& problem = problem_of_(record);
    if (problem.domain_pddl != last_) {
      check_model_domain(model_, problem.domain_pddl, problem.problem_id + "/domain.pddl", allow_, hint_);
      last_ = problem.domain_pddl;
    }
    return true;
  }

 private:
  formats::RecordSource<R>& inner_;
  const ModelInput& model_;
  bool allow_;
  std::string hint_;
  ProblemOf problem_of_;
  std::string last_;
};
// The model input of a step, loaded once per process for each model file: kept (a few, least
// recently used out) by the file's path, size, modification time and end-marker file hash, so a
// distributed worker running shard after shard with the same model (its copy kept by content
// hash, pipelines/distributed/worker_loop.cpp) parses it once, as a local run does.
std::shared_ptr<const ModelInput> load_model_input(const StageRun& run, const std::string& stage);
// The same from a model file named on a command line (explica score, plan --search ff-expd,
// explain, serve --model, the Python module): bad provenance is a cli::InputError naming the file.
ModelInput load_model_file(const std::string& path);

// Parameter tables that stages and CLI flags share (shared_parameters.cpp): the search and its
// limits (solve, synthesize, explica plan) and the CRF trainer options (train, explica train/cv).
inline constexpr std::uint64_t kMaxFirstIndex = 1'000'000'000'000'000;  // 10^15
std::vector<ParameterSpec> search_parameters();
// The four limits alone, with their defaults (text) and what they bound ("per problem", "per
// search call"): solve and synthesize bound each problem, candidates each search call.
struct SearchLimitDefaults {
  std::string max_expansions, max_evaluations, time_limit, memory_mb;
};
inline const SearchLimitDefaults kProblemSearchLimits{"0", "200000", "30", "2048"};
inline const SearchLimitDefaults kCandidateSearchLimits{"5000", "50000", "10", "1024"};
std::vector<ParameterSpec> search_limit_parameters(const SearchLimitDefaults& defaults, const std::string& per);
// The limits of search_parameters() as a step gave them (solve, candidates, synthesize).
planner::SearchLimits search_limits(StageParameters& parameters);
// The FF techniques of search_parameters() (goal_agenda, added_goal_deletion: solve, synthesize).
planner::FfTechniques ff_techniques(StageParameters& parameters);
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
