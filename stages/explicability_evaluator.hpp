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
// (PlanFeaturizer::step_items_decompose: the paper's) a step's state scores are summed from cached
// rows (StepScorer below), without attribute names or the indexed feature loop.  Chain steps and
// node data come from crf::RecycledAllocator (blocks freed last, still in cache), and the Viterbi
// steps run in AVX-512 masks where the CPU has them; every one of these gives the bits of the
// plain computation (tests/stages/synthesize_test.cpp, tests/crf).  tests/bench/ffexpd_bench
// --problems 60 --repeat 5: an evaluation about 1.4x a plain FF one (1.6x before issue 26).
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

// The state scores of a step whose item decomposes (PlanFeaturizer::step_items_decompose: the
// action-only item, then the added, deleted and state facts' attributes), from cached rows: what
// Model::item_scores makes of the encoded step_item(before, op, after), bit for bit.  item_scores
// adds an item's attributes in order, and the action-only attributes come first, so the
// action-only item's row (cached per operator by the caller) is the sum's first part; then one
// dense row per added, deleted and state fact in the item's order: the attribute's weight per
// label and +0.0 where the model has no feature.  Adding +0.0 leaves each sum as the scalar loop
// has it (the sums start at +0.0 and so are never -0.0), and a dense row is two or four vector
// additions where the scalar loop made one indexed addition per feature (issue 26: the step's
// item_scores was a fifth of FF-EXPD's CRF part).
class StepScorer {
 public:
  // The featurizer's templates must decompose (throws std::invalid_argument otherwise).
  StepScorer(const planner::Task& task, const crf::Model& model, const PlanFeaturizer& featurizer,
             const FeatureTemplates& templates);
  // action_row: Model::item_scores of the encoded action_only_item(op), label_count() entries.
  // The span (label_count() entries, more behind them) stays valid until the next call.
  std::span<const double> score(std::span<const double> action_row, const planner::State& before,
                                planner::OperatorId op, const planner::State& after);

 private:
  const planner::Task& task_;
  FeatureTemplates templates_;
  std::size_t labels_ = 0, stride_ = 0;  // L and L padded to eight
  // Per fact: its state / added / deleted attribute's dense row (num_facts x stride_, padding 0),
  // and whether the model has that attribute at all (no row to add when not).
  std::vector<double> state_rows_, added_rows_, deleted_rows_;
  std::vector<char> state_known_, added_known_, deleted_known_;
  std::vector<double> row_;                 // stride_
  std::vector<const double*> rows_to_add_;  // the dense rows of one step, in order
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
  // FF's goal agenda and added-goal deletion (planner/search/goal_agenda.hpp) work on h_FF's part:
  // within an agenda stage h_FF and the relaxed suffix of π̄ aim at the stage's goals, so the CRF
  // sees the prefix and a relaxed plan to those goals, not to all of G' (the paper is silent; EHC
  // compares values only within a stage, and the last stage is G' itself, as without an agenda).
  bool set_goal(const planner::Goal* goal) override { return ff_.set_goal(goal); }
  const planner::RelaxedPlan* relaxed_plan() const override { return ff_.relaxed_plan(); }

  const PredictedExplicability& last() const { return last_; }

 private:
  struct PrefixChain;
  void evaluate_incrementally(const planner::EvaluationContext& context, const planner::RelaxedPlan& relaxed,
                              planner::Evaluation& out);
  void evaluate_from_scratch(const planner::EvaluationContext& context, const planner::RelaxedPlan& relaxed);
  void encode(const formats::FeatureItem& item);
  // The step's item in model ids into item_ (templates whose step items do not decompose).
  void encode_step(const planner::State& before, planner::OperatorId op, const planner::State& after);
  std::span<const double> action_only_scores(planner::OperatorId op);
  std::uint32_t intern_label_set(std::vector<std::string> set);
  void measure_labels(const std::vector<std::uint32_t>& labels);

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

  // The state-score rows of action-only items by operator, filled on first use.
  std::vector<double> action_only_scores_;  // num_operators x L
  std::vector<char> action_only_scored_;
  // When step items decompose: the step's state scores from cached rows.
  bool cached_steps_ = false;
  bool keep_states_ = true;  // nodes keep their state (their children's `before`)
  std::unique_ptr<StepScorer> step_scorer_;

  // Scratch, reused across evaluations.
  formats::FeatureItem action_item_;  // an action-only item (its strings' storage reused)
  std::vector<crf::NamedAttribute> named_;
  crf::EncodedSequence encoded_;
  std::vector<const double*> suffix_rows_;  // rows of action_only_scores_ (never reallocated)
  std::vector<crf::AttributeValue> item_;
  std::vector<formats::StepLabel> labels_;
  std::vector<std::uint32_t> path_;
};

}  // namespace explica::stages
