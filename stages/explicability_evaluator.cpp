#include "stages/explicability_evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "stages/score.hpp"

namespace explica::stages {

ExplicabilityMode parse_explicability_mode(std::string_view name) {
  if (name == "theta") return ExplicabilityMode::theta;
  if (name == "beta") return ExplicabilityMode::beta;
  if (name == "both") return ExplicabilityMode::both;
  throw std::invalid_argument("mode must be theta, beta or both, not '" + std::string(name) + "'");
}

const char* to_string(ExplicabilityMode mode) {
  switch (mode) {
    case ExplicabilityMode::theta: return "theta";
    case ExplicabilityMode::beta: return "beta";
    case ExplicabilityMode::both: return "both";
  }
  return "?";
}

std::int64_t combine_value(std::int64_t h_cost, double theta, double beta, std::size_t actions,
                           const ExplicabilityObjective& objective) {
  if (h_cost >= planner::kInfiniteCost) return planner::kInfiniteCost;
  const double n = static_cast<double>(actions);
  const double penalty_theta = n * (1.0 - theta);
  const double penalty_beta = (n + 1.0) * (1.0 - beta);
  double penalty = 0;
  switch (objective.mode) {
    case ExplicabilityMode::theta: penalty = penalty_theta; break;
    case ExplicabilityMode::beta: penalty = penalty_beta; break;
    case ExplicabilityMode::both: penalty = 0.5 * (penalty_theta + penalty_beta); break;
  }
  const double learned = static_cast<double>(kValueScale) * objective.alpha * penalty;
  return kValueScale * h_cost + static_cast<std::int64_t>(std::llround(learned));
}

// What a search node keeps: the CRF chain of its prefix (sharing the ancestors' steps) and its
// state, the `before` of its children's step features.
struct ExplicabilityEvaluator::PrefixChain final : planner::NodeData {
  crf::ChainState chain;
  planner::State state;             // empty unless keep_states_
  std::int64_t goal_distance = -1;  // h_FF(G) of `state` when goal_progress is on (its children's "before")
};

ExplicabilityEvaluator::ExplicabilityEvaluator(const planner::Task& task, const std::vector<std::string>& public_goal,
                                               const ExplicabilityModel& model, ExplicabilityObjective objective,
                                               bool incremental)
    : model_(model),
      objective_(objective),
      incremental_(incremental),
      // The relaxed plans of the "ff" configuration (planner::solve_task), so α = 0 is FF exactly.
      ff_(task, std::nullopt,
          task.unit_cost() ? planner::FfEvaluator::Extraction::layered : planner::FfEvaluator::Extraction::best_supporters),
      featurizer_(task, public_goal, model.templates),
      theta_(measures::make_explicability_measure(model.explicability)),
      beta_(measures::make_predictability_measure(model.predictability)) {
  if (!model_.model) throw std::invalid_argument("FF-EXPD needs a CRF model");
  if (!(objective_.alpha >= 0)) throw std::invalid_argument("alpha must be >= 0");
  eq6_eq7_ = theta_->name() == "eq6" && beta_->name() == "eq7";
  const std::uint32_t L = model_.model->label_count();
  empty_set_ = intern_label_set({});
  start_set_ = intern_label_set({std::string(measures::kStartLabel)});
  for (std::uint32_t y = 0; y < L; ++y) {
    formats::StepLabel label = decode_step_label(model_.model->label_name(y), model_.scheme);
    LabelSets sets{intern_label_set(label.current), intern_label_set(label.next), false};
    std::vector<std::string> current = label.current;
    std::sort(current.begin(), current.end());
    current.erase(std::unique(current.begin(), current.end()), current.end());
    sets.single = current.size() == 1;
    sets_.push_back(sets);
    decoded_.push_back(std::move(label));
  }
  action_only_scores_.resize(task.num_operators() * L);
  action_only_scored_.assign(task.num_operators(), 0);
  cached_steps_ = featurizer_.step_items_decompose();
  if (cached_steps_) step_scorer_ = std::make_unique<StepScorer>(task, *model_.model, featurizer_, model_.templates);
  // A step encoded from cached ids reads its `before` state only for the added and deleted
  // templates; without them (the paper's templates) a node need not copy its state.
  keep_states_ = !cached_steps_ || model_.templates.added || model_.templates.deleted;
}

std::uint32_t ExplicabilityEvaluator::intern_label_set(std::vector<std::string> set) {
  std::sort(set.begin(), set.end());
  set.erase(std::unique(set.begin(), set.end()), set.end());
  for (std::uint32_t k = 0; k < interned_sets_.size(); ++k)
    if (interned_sets_[k] == set) return k;
  interned_sets_.push_back(std::move(set));
  return static_cast<std::uint32_t>(interned_sets_.size() - 1);
}

void ExplicabilityEvaluator::encode(const formats::FeatureItem& item) {
  named_.clear();
  for (const auto& a : item.attributes) named_.push_back({a.name, a.value});
  encoded_.clear();
  model_.model->encode_item(named_, encoded_);
  item_.clear();
  for (std::size_t k = 0; k < encoded_.attribute_ids.size(); ++k)
    item_.push_back({encoded_.attribute_ids[k], encoded_.values[k]});
}

std::span<const double> ExplicabilityEvaluator::action_only_scores(planner::OperatorId op) {
  const auto o = static_cast<std::size_t>(op);
  const std::size_t L = model_.model->label_count();
  const std::span<double> row(action_only_scores_.data() + o * L, L);
  if (!action_only_scored_[o]) {
    featurizer_.action_only_item(op, action_item_);
    encode(action_item_);
    model_.model->item_scores(item_, row);
    action_only_scored_[o] = 1;
  }
  return row;
}

namespace {

// Two doubles, one SSE2 register (every x86-64 has it; other targets get GCC's generic vectors).
typedef double Pair __attribute__((vector_size(16), may_alias));

// row[0 .. 2N) += each of rows[k][0 .. 2N), k in order, in registers (a loop over memory made GCC
// spill and reload its generic vectors through the stack at every row).  Rows are 16-byte aligned.
template <int N>
void add_rows(double* row, const double* const* rows, std::size_t count) {
  Pair sum[N];
#pragma GCC unroll 16
  for (int n = 0; n < N; ++n) sum[n] = reinterpret_cast<const Pair*>(row)[n];
  for (std::size_t k = 0; k < count; ++k) {
    const auto* dense = reinterpret_cast<const Pair*>(rows[k]);
#pragma GCC unroll 16
    for (int n = 0; n < N; ++n) sum[n] += dense[n];
  }
#pragma GCC unroll 16
  for (int n = 0; n < N; ++n) reinterpret_cast<Pair*>(row)[n] = sum[n];
}

void add_rows(double* row, std::size_t width, const double* const* rows, std::size_t count) {
  if (width == 8) return add_rows<4>(row, rows, count);
  if (width == 16) return add_rows<8>(row, rows, count);
  for (std::size_t k = 0; k < count; ++k)
    for (std::size_t y = 0; y < width; ++y) row[y] += rows[k][y];
}

}  // namespace

StepScorer::StepScorer(const planner::Task& task, const crf::Model& model, const PlanFeaturizer& featurizer,
                       const FeatureTemplates& templates)
    : task_(task), templates_(templates), labels_(model.label_count()), stride_((labels_ + 7) / 8 * 8) {
  if (!featurizer.step_items_decompose()) throw std::invalid_argument("StepScorer: the templates' step items do not decompose");
  const crf::Dictionary& names = model.attributes();
  const auto dense_rows = [&](bool on, auto attribute, std::vector<double>& rows, std::vector<char>& known) {
    if (!on) return;
    rows.assign(task.num_facts() * stride_, 0.0);
    known.assign(task.num_facts(), 0);
    for (std::size_t f = 0; f < task.num_facts(); ++f) {
      const std::optional<std::uint32_t> id = names.find(attribute(static_cast<planner::FactId>(f)));
      if (!id) continue;
      const crf::AttributeValue one{*id, 1.0};
      model.item_scores(std::span<const crf::AttributeValue>(&one, 1), std::span<double>(rows.data() + f * stride_, labels_));
      known[f] = 1;
    }
  };
  dense_rows(templates.state, [&](planner::FactId f) { return featurizer.state_attribute(f); }, state_rows_, state_known_);
  dense_rows(templates.added, [&](planner::FactId f) { return featurizer.added_attribute(f); }, added_rows_, added_known_);
  dense_rows(templates.deleted, [&](planner::FactId f) { return featurizer.deleted_attribute(f); }, deleted_rows_,
             deleted_known_);
  row_.assign(stride_, 0.0);
}

std::span<const double> StepScorer::score(std::span<const double> action_row, const planner::State& before,
                                          planner::OperatorId op, const planner::State& after) {
  if (action_row.size() != labels_) throw std::invalid_argument("StepScorer: one action-only score per label expected");
  std::copy(action_row.begin(), action_row.end(), row_.begin());
  std::fill(row_.begin() + static_cast<std::ptrdiff_t>(labels_), row_.end(), 0.0);
  rows_to_add_.clear();
  const auto add = [&](const std::vector<double>& rows, const std::vector<char>& known, planner::FactId f) {
    const auto k = static_cast<std::size_t>(f);
    if (known[k]) rows_to_add_.push_back(rows.data() + k * stride_);
  };
  // The order of PlanFeaturizer::step_item: added, deleted, then state facts (in id order).
  const planner::Operator& o = task_.op(op);
  if (templates_.added)
    for (auto f : o.add)
      if (!before.test(f)) add(added_rows_, added_known_, f);
  if (templates_.deleted)
    for (auto f : o.del)
      if (before.test(f) && !after.test(f)) add(deleted_rows_, deleted_known_, f);
  if (templates_.state) for_each_fact(after, [&](planner::FactId f) { add(state_rows_, state_known_, f); });
  add_rows(row_.data(), stride_, rows_to_add_.data(), rows_to_add_.size());
  return {row_.data(), labels_};
}

void ExplicabilityEvaluator::encode_step(const planner::State& before, planner::OperatorId op,
                                         const planner::State& after) {
  encode(featurizer_.step_item(before, op, after));
}

void ExplicabilityEvaluator::measure_labels(const std::vector<std::uint32_t>& y) {
  const std::size_t n = y.empty() ? 0 : y.size() - 1;
  last_.actions = n;
  if (!eq6_eq7_) {
    labels_.resize(y.size());
    for (std::size_t i = 0; i < y.size(); ++i) labels_[i] = decoded_[y[i]];
    last_.theta = (*theta_)(labels_);
    last_.beta = (*beta_)(labels_);
    return;
  }
  // Eq. 6 and Eq. 7 exactly as stages/measures computes them, on interned label sets, in one
  // backward pass over the labels (no scratch arrays).  With cur_i the current set of item i
  // (START's for i = 0) and nxt_i its next set: item i is predictable when its current set is a
  // single task and nxt_i is the current set at the first later item whose set differs from
  // cur_i (cur_n when none does), or every next set from i on is empty.
  if (n == 0) {
    last_.theta = last_.beta = 1.0;
    return;
  }
  std::size_t explicable = 0, predictable = 0;
  bool next_empty_from = true;             // nxt_k is empty for every k >= i
  std::uint32_t at_change = 0, later = 0;  // cur at the first change after i; cur_{i+1}
  for (std::size_t i = n + 1; i-- > 0;) {
    const LabelSets& sets = sets_[y[i]];
    const std::uint32_t cur = i == 0 ? start_set_ : sets.current;
    const std::uint32_t nxt = sets.next;
    if (i > 0 && cur != empty_set_) ++explicable;
    next_empty_from = next_empty_from && nxt == empty_set_;
    if (i == n || later != cur) at_change = i == n ? cur : later;
    const bool single = i == 0 || sets.single;
    if (single && (nxt == at_change || next_empty_from)) ++predictable;
    later = cur;
  }
  last_.theta = static_cast<double>(explicable) / static_cast<double>(n);
  last_.beta = static_cast<double>(predictable) / static_cast<double>(n + 1);
}

void ExplicabilityEvaluator::evaluate_incrementally(const planner::EvaluationContext& c,
                                                    const planner::RelaxedPlan& relaxed, planner::Evaluation& out) {
  const crf::Model& model = *model_.model;
  auto node = std::allocate_shared<PrefixChain>(crf::RecycledAllocator<PrefixChain>{});
  const auto* parent = static_cast<const PrefixChain*>(c.parent_data);
  if (!parent || c.via == planner::kNoOperator) {
    encode(featurizer_.start_item(c.state));
    node->chain = crf::extend(model, crf::start_chain(model), item_, crf::ChainScores::viterbi);
  } else {
    // goal_progress compares h_FF(G) before and after the step; the featurizer remembers the
    // "before" of its previous call, which in a search is another node, so set it to the parent's
    // (kept on the parent: recomputing it with start_item(parent->state) cost a fifth of an
    // evaluation under the "ours" templates).
    if (model_.templates.goal_progress) featurizer_.set_previous_goal_distance(parent->goal_distance);
    if (cached_steps_) {
      const std::span<const double> row = step_scorer_->score(action_only_scores(c.via), parent->state, c.via, c.state);
      node->chain = crf::extend_scored(model, parent->chain, row, crf::ChainScores::viterbi);
    } else {
      encode_step(parent->state, c.via, c.state);
      node->chain = crf::extend(model, parent->chain, item_, crf::ChainScores::viterbi);
    }
  }
  if (keep_states_) node->state = c.state;
  if (model_.templates.goal_progress) node->goal_distance = featurizer_.previous_goal_distance();
  suffix_rows_.resize(relaxed.operators.size());
  for (std::size_t t = 0; t < relaxed.operators.size(); ++t)
    suffix_rows_[t] = action_only_scores(relaxed.operators[t]).data();
  crf::viterbi_from(model, node->chain, std::span<const double* const>(suffix_rows_), path_);
  measure_labels(path_);
  out.data = std::move(node);
}

void ExplicabilityEvaluator::evaluate_from_scratch(const planner::EvaluationContext& c,
                                                   const planner::RelaxedPlan& relaxed) {
  std::vector<formats::FeatureItem> items = featurizer_.featurize(c.prefix());
  for (planner::OperatorId op : relaxed.operators) items.push_back(featurizer_.action_only_item(op));
  const std::vector<formats::StepLabel> labels = predict_labels(*model_.model, items, model_.scheme);
  last_.actions = labels.size() - 1;
  last_.theta = (*theta_)(labels);
  last_.beta = (*beta_)(labels);
}

void ExplicabilityEvaluator::evaluate(const planner::EvaluationContext& c, planner::Evaluation& out) {
  ff_.evaluate(c, out);
  last_.h_cost = out.value;
  if (out.value >= planner::kInfiniteCost) return;
  const planner::RelaxedPlan& relaxed = ff_.last_relaxed_plan();
  if (incremental_) evaluate_incrementally(c, relaxed, out);
  else evaluate_from_scratch(c, relaxed);
  out.value = combine_value(out.value, last_.theta, last_.beta, last_.actions, objective_);
}

}  // namespace explica::stages
