#pragma once
// FF-EXPD's heuristic (paper Algorithm 1, lines 8-14): h = f(θ, β, h_cost) for a search node n,
// with θ and β predicted by the CRF on π̄ = (the plan prefix to n, full plan and state features)
// ⊕ (n's relaxed plan to the robot's goal G', action-only features).
//
// The combination f (the paper leaves it open).  With N = |π̄| real actions,
//   penalty_θ = N (1 − θ)          the predicted number of inexplicable actions in π̄,
//   penalty_β = (N + 1) (1 − β)    the predicted number of unpredictable ones,
//   penalty   = penalty_θ (mode theta), penalty_β (beta), their mean (both),
//   h         = kValueScale · h_FF + round(kValueScale · α · penalty).
// So α prices one inexplicable (unpredictable) action in plan steps: α = 1 trades one step of
// plan length for one action the human can explain.  A count rather than a fraction keeps the
// learned term from fading as the relaxed plan shrinks near the goal.  The hook's values are
// integers; kValueScale gives the real-valued term a resolution of 1/1000 step and, since it
// multiplies h_FF exactly, α = 0 orders nodes exactly as plain FF does (same plan).
//
// Incremental evaluation (DESIGN §5): each node keeps the CRF chain state of its prefix
// (crf::ChainState, shared with its ancestors, Viterbi only), its state when its children's steps
// read it, and its h_FF(G) under goal_progress; a child costs one featurized step, one chain
// extend and a Viterbi pass over the relaxed suffix — O(suffix), not O(plan).  The suffix's
// state-score rows are cached per operator, and with templates whose step items decompose
// (PlanFeaturizer::step_items_decompose: the paper's) a step is encoded from model ids cached per
// operator and fact, without building attribute names (tests/bench/ffexpd_bench: an evaluation
// about 1.4x a plain FF one).
// Constructed with incremental = false, the evaluator recomputes everything from the path (context.prefix()) with
// the featurizer and the CRF's own tagger, the reference the incremental path must equal.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "crf/chain_state.hpp"
#include "crf/model.hpp"
#include "planner/search/evaluator.hpp"
#include "planner/task.hpp"
#include "stages/label_encoding.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/plan_features.hpp"

namespace explica::stages {

enum class ExplicabilityMode { theta, beta, both };
ExplicabilityMode parse_explicability_mode(std::string_view name);  // theta | beta | both; throws std::invalid_argument
const char* to_string(ExplicabilityMode mode);

inline constexpr std::int64_t kValueScale = 1000;

struct ExplicabilityObjective {
  ExplicabilityMode mode = ExplicabilityMode::theta;
  double alpha = 1.0;  // >= 0
};

// f above.  `actions` = N, the real actions of π̄.
std::int64_t combine_value(std::int64_t h_cost, double theta, double beta, std::size_t actions,
                           const ExplicabilityObjective& objective);

struct ExplicabilityModel {
  const crf::Model* model = nullptr;  // shared read-only; must outlive the evaluator
  FeatureTemplates templates;         // those the model was trained with
  LabelScheme scheme = LabelScheme::Pair;
  std::string explicability = "eq6";
  std::string predictability = "eq7";
};

// What the latest evaluation predicted for π̄.
struct PredictedExplicability {
  double theta = 1.0;
  double beta = 1.0;
  std::size_t actions = 0;  // N = prefix + relaxed suffix
  std::int64_t h_cost = 0;  // h_FF to G'
};

class ExplicabilityEvaluator final : public planner::Evaluator {
 public:
  // `public_goal` (G) is what the featurizer sees; the task's goal (G') is what h_FF and the
  // relaxed suffix aim at.  Throws std::invalid_argument for an unknown measure name.
  ExplicabilityEvaluator(const planner::Task& task, const std::vector<std::string>& public_goal,
                         const ExplicabilityModel& model, ExplicabilityObjective objective, bool incremental = true);

  void evaluate(const planner::EvaluationContext& context, planner::Evaluation& out) override;
  bool provides_preferred() const override { return true; }
  std::string name() const override { return "ff-expd"; }

  const PredictedExplicability& last() const { return last_; }

 private:
  struct PrefixChain;
  void evaluate_incrementally(const planner::EvaluationContext& context, const planner::RelaxedPlan& relaxed,
                              planner::Evaluation& out);
  void evaluate_from_scratch(const planner::EvaluationContext& context, const planner::RelaxedPlan& relaxed);
  void encode(const formats::FeatureItem& item);
  // The step's item in model ids into item_: from the caches below when the featurizer's step
  // items decompose (the same attributes in the same order as encode(step_item(...))).
  void encode_step(const planner::State& before, planner::OperatorId op, const planner::State& after);
  const std::vector<crf::AttributeValue>& action_only_encoding(planner::OperatorId op);
  std::span<const double> action_only_scores(planner::OperatorId op);
  std::uint32_t intern_label_set(std::vector<std::string> set);
  void measure_labels(const std::vector<std::uint32_t>& labels);

  const planner::Task& task_;
  ExplicabilityModel model_;
  ExplicabilityObjective objective_;
  bool incremental_;
  bool eq6_eq7_;  // the default measures run on label ids without decoding
  planner::FfEvaluator ff_;
  PlanFeaturizer featurizer_;
  std::unique_ptr<measures::ExplicabilityMeasure> theta_;
  std::unique_ptr<measures::PredictabilityMeasure> beta_;
  PredictedExplicability last_;

  // Per CRF label: its decoded step label, and its current/next sets as interned ids.
  std::vector<formats::StepLabel> decoded_;
  struct LabelSets {
    std::uint32_t current = 0, next = 0;
    bool single = false;  // the current set is one task
  };
  std::vector<LabelSets> sets_;  // one cache line per few labels: Eq. 6/7 read all three
  std::uint32_t start_set_ = 0, empty_set_ = 0;
  std::vector<std::vector<std::string>> interned_sets_;

  // Encodings of action-only items by operator and their state-score rows, filled on first use.
  std::vector<std::vector<crf::AttributeValue>> action_only_;
  std::vector<char> action_only_known_;
  std::vector<double> action_only_scores_;  // num_operators x L
  std::vector<char> action_only_scored_;
  // Model ids of each fact's state / added / deleted attribute (Dictionary::kUnknown when the
  // model has none), when step items decompose.
  bool cached_steps_ = false;
  bool keep_states_ = true;  // nodes keep their state (their children's `before`)
  std::vector<std::uint32_t> state_ids_, added_ids_, deleted_ids_;

  // Scratch, reused across evaluations.
  std::vector<crf::NamedAttribute> named_;
  crf::EncodedSequence encoded_;
  std::vector<const double*> suffix_rows_;  // rows of action_only_scores_ (never reallocated)
  std::vector<crf::AttributeValue> item_;
  std::vector<formats::StepLabel> labels_;
  std::vector<std::uint32_t> path_;
};

}  // namespace explica::stages
