#include "crf/chain_state.hpp"

#include <cmath>
#include <stdexcept>

namespace explica::crf {

ChainStep::ChainStep(std::uint32_t labels) : labels_(labels) {
  if (labels > kInlineLabels) {
    viterbi_heap_ = std::make_unique<double[]>(labels);
    backpointers_heap_ = std::make_unique<std::uint32_t[]>(labels);
  }
}

std::span<const double> ChainState::viterbi_scores() const {
  if (!last_) return {};
  return last_->viterbi();
}

double ChainState::prefix_log_partition(const Model& model) const {
  if (!last_) return 0;
  if (last_->forward.empty()) throw std::logic_error("prefix_log_partition: the chain was extended for Viterbi only");
  double z = 0;
  for (std::uint32_t i = 0; i < model.label_count(); ++i) z += last_->forward[i] * model.tables().end[i];
  return last_->log_forward_scale + std::log(z);
}

namespace {
// Per-thread scratch: extend and viterbi_from run once per search node.
struct ChainScratch {
  std::vector<double> scores;
  std::vector<double> delta;
  std::vector<std::uint32_t> back;
};
ChainScratch& thread_scratch() {
  thread_local ChainScratch scratch;
  return scratch;
}
}  // namespace

ChainState start_chain(const Model&) { return ChainState(); }

ChainState extend(const Model& model, const ChainState& state, std::span<const AttributeValue> item,
                  ChainScores what) {
  std::vector<double>& scores = thread_scratch().scores;
  scores.resize(model.label_count());
  model.item_scores(item, scores);
  return extend_scored(model, state, scores, what);
}

ChainState extend_scored(const Model& model, const ChainState& state, std::span<const double> scores,
                         ChainScores what) {
  const std::uint32_t L = model.label_count();
  const TransitionTables& tables = model.tables();
  const bool with_forward = what == ChainScores::viterbi_and_forward;
  if (with_forward && state.last() && state.last()->forward.empty())
    throw std::logic_error("extend: the forward vector of a chain extended for Viterbi only cannot be continued");
  if (scores.size() < L) throw std::invalid_argument("extend_scored: one state score per label expected");

  // From the blocks freed last (RecycledAllocator): a search frees a breadth-first layer's nodes
  // at once and makes as many again; a step is ~300 bytes, past glibc's fast bins, and malloc's
  // fresh blocks and consolidation, with the cache misses they caused in h_FF's tables, were a
  // tenth of an FF-EXPD evaluation (issue 26).
  auto step = std::allocate_shared<ChainStep>(RecycledAllocator<ChainStep>{}, L);
  step->previous = state.last();
  step->length = state.length() + 1;
  if (!state.last()) viterbi_first(tables, scores.data(), step->viterbi().data());
  else
    viterbi_step(tables, state.last()->viterbi().data(), scores.data(), step->viterbi().data(),
                 step->backpointers().data());
  if (!with_forward) return ChainState(std::move(step));
  step->forward.assign(L, 0.0);
  if (!state.last()) {
    for (std::uint32_t j = 0; j < L; ++j) step->forward[j] = tables.start[j] * std::exp(scores[j]);
  } else {
    const ChainStep& prev = *state.last();
    for (std::uint32_t i = 0; i < L; ++i)
      for (std::uint32_t j = 0; j < L; ++j) step->forward[j] += prev.forward[i] * tables.transition[i * L + j];
    for (std::uint32_t j = 0; j < L; ++j) step->forward[j] *= std::exp(scores[j]);
    step->log_forward_scale = prev.log_forward_scale;
  }
  double sum = 0;
  for (const double v : step->forward) sum += v;
  for (auto& v : step->forward) v /= sum;
  step->log_forward_scale += std::log(sum);
  return ChainState(std::move(step));
}

ChainState extend(const Model& model, const ChainState& state, const EncodedSequence& items) {
  ChainState s = state;
  std::vector<AttributeValue> item;
  for (std::size_t t = 0; t < items.length(); ++t) {
    item.clear();
    for (auto k = items.item_begin[t]; k < items.item_begin[t + 1]; ++k)
      item.push_back({items.attribute_ids[k], items.values[k]});
    s = extend(model, s, item);
  }
  return s;
}

std::vector<std::uint32_t> viterbi_from(const Model& model, const ChainState& state, const EncodedSequence& suffix) {
  std::vector<double> scores;
  model.state_scores(suffix, scores);
  std::vector<std::uint32_t> labels;
  viterbi_from(model, state, scores, labels);
  return labels;
}

namespace {

// Viterbi over prefix + S suffix items whose state-score rows are row(0) .. row(S - 1).
template <class Row>
void decode_from(const Model& model, const ChainState& state, std::size_t S, Row row,
                 std::vector<std::uint32_t>& labels) {
  const std::uint32_t L = model.label_count();
  const TransitionTables& tables = model.tables();
  const std::size_t P = state.length();
  labels.resize(P + S);
  if (P + S == 0) return;
  // delta[t] and backpointers for suffix items.
  ChainScratch& scratch = thread_scratch();
  scratch.delta.resize(S * L);
  scratch.back.resize(S * L);
  double* delta = scratch.delta.data();
  std::uint32_t* back = scratch.back.data();
  for (std::size_t t = 0; t < S; ++t) {
    if (t == 0 && P == 0) viterbi_first(tables, row(0), delta);
    else {
      const double* previous = t == 0 ? state.last()->viterbi().data() : delta + (t - 1) * L;
      viterbi_step(tables, previous, row(t), delta + t * L, back + t * L);
    }
  }
  const double* final_vector = S > 0 ? delta + (S - 1) * L : state.last()->viterbi().data();
  std::uint32_t y = viterbi_final(tables, final_vector).first;
  labels[P + S - 1] = y;
  for (std::size_t t = S; t-- > 1;) {
    y = back[t * L + y];
    labels[P + t - 1] = y;
  }
  if (S > 0 && P > 0) {
    y = back[y];  // suffix item 0 points into the prefix's last item
    labels[P - 1] = y;
  }
  const ChainStep* step = state.last().get();
  for (std::size_t t = P; t-- > 1;) {
    y = step->backpointers()[y];
    labels[t - 1] = y;
    step = step->previous.get();
  }
}

}  // namespace

void viterbi_from(const Model& model, const ChainState& state, std::span<const double> suffix_scores,
                  std::vector<std::uint32_t>& labels) {
  const std::uint32_t L = model.label_count();
  if (suffix_scores.size() % L != 0) throw std::invalid_argument("viterbi_from: suffix scores are not rows of L");
  const double* scores = suffix_scores.data();
  decode_from(model, state, suffix_scores.size() / L, [&](std::size_t t) { return scores + t * L; }, labels);
}

void viterbi_from(const Model& model, const ChainState& state, std::span<const double* const> suffix_rows,
                  std::vector<std::uint32_t>& labels) {
  decode_from(model, state, suffix_rows.size(), [&](std::size_t t) { return suffix_rows[t]; }, labels);
}

}  // namespace explica::crf
