#include "crf/chain_hessian.hpp"

#include <algorithm>

namespace explica::crf {

ChainHessian::ChainHessian(const Dataset& data, std::vector<std::uint32_t> sequences, const FeatureIndex& index,
                           double c2, unsigned threads, std::vector<std::uint32_t> disabled)
    : ChainSums(data, std::move(sequences), index, c2, threads, std::move(disabled)) {
  const std::uint32_t L = index_.label_count;
  const std::size_t F = index_.feature_count();
  std::size_t longest = 0, items = 0;
  item_offset_.reserve(sequences_.size() + 1);
  for (const auto s : sequences_) {
    item_offset_.push_back(items);
    items += data_.sequence_length(s);
    longest = std::max<std::size_t>(longest, data_.sequence_length(s));
  }
  item_offset_.push_back(items);
  for (const auto& cut : reduction_blocks(data_, sequences_)) {
    Block block;
    block.first = cut.first;
    block.last = cut.last;
    block.product.assign(F, 0.0);
    block.pair_sums.assign(std::size_t{L} * L, 0.0);
    blocks_.push_back(std::move(block));
  }
  scratch_.resize(std::min<std::size_t>(threads_, kReductionBlocks));
  for (auto& s : scratch_) {
    s.ws.reserve(longest, L);
    s.r_scores.resize(longest * L);
    s.r_alpha.resize(longest * L);
    s.r_beta.resize(longest * L);
    s.tmp.resize(L);
    s.r_tmp.resize(L);
  }
  alpha_.resize(items * L);
  beta_.resize(items * L);
  potential_.resize(items * L);
  pair_sums_.resize(std::size_t{L} * L);
  v_masked_.resize(F);
  r_transition_.resize(std::size_t{L} * L);
  r_transition_transposed_.resize(std::size_t{L} * L);
}

void ChainHessian::set_point(std::span<const double> w) {
  tables_ = make_transition_tables(index_, w);
  run_reduction_blocks(blocks_.size(), threads_, [&](std::size_t b, unsigned worker) {
    point_block(blocks_[b], w, scratch_[worker]);
  });
  std::fill(pair_sums_.begin(), pair_sums_.end(), 0.0);
  for (const auto& block : blocks_)
    for (std::size_t k = 0; k < pair_sums_.size(); ++k) pair_sums_[k] += block.pair_sums[k];
}

void ChainHessian::point_block(Block& block, std::span<const double> w, Scratch& scratch) {
  const std::uint32_t L = index_.label_count;
  Workspace& ws = scratch.ws;
  std::fill(block.pair_sums.begin(), block.pair_sums.end(), 0.0);
  for (std::size_t n = block.first; n < block.last; ++n) {
    const SequenceView view = sequence_view(data_, sequences_[n], scratch.ws.attribute_ids);
    const std::size_t T = view.length();
    compute_state_scores(index_, w, view, ws.scores);
    forward_backward(tables_, T, ws, block.pair_sums);
    const std::size_t first = row(n, 0);
    std::copy_n(ws.alpha.begin(), T * L, alpha_.begin() + static_cast<std::ptrdiff_t>(first));
    std::copy_n(ws.beta.begin(), T * L, beta_.begin() + static_cast<std::ptrdiff_t>(first));
    for (std::size_t t = 0; t < T; ++t) {
      const double inv = 1.0 / ws.norm[t];
      const double* e = ws.exp_scores.data() + t * L;
      double* g = potential_.data() + first + t * L;
      for (std::uint32_t j = 0; j < L; ++j) g[j] = e[j] * inv;
    }
  }
}

void ChainHessian::product_block(Block& block, std::span<const double> v, Scratch& scratch) const {
  const std::uint32_t L = index_.label_count;
  std::fill(block.product.begin(), block.product.end(), 0.0);
  double* out = block.product.data();
  double* q = out + index_.transition_offset();  // pair sums, not yet times the transition factor
  const double* v_start = v.data() + index_.start_offset();
  const double* v_end = v.data() + index_.end_offset();
  const double* m_t = tables_.transition_transposed.data();
  const double* mv = r_transition_.data();
  const double* mv_t = r_transition_transposed_.data();
  const std::uint32_t* begin = index_.attribute_begin.data();
  const std::uint32_t* label = index_.feature_label.data();
  double* tmp = scratch.tmp.data();
  double* r_tmp = scratch.r_tmp.data();
  for (std::size_t n = block.first; n < block.last; ++n) {
    const SequenceView view = sequence_view(data_, sequences_[n], scratch.ws.attribute_ids);
    const std::size_t T = view.length();
    if (T == 0) continue;
    compute_state_scores(index_, v, view, scratch.r_scores);
    const double* vs = scratch.r_scores.data();
    const double* a = forward(n, 0);
    const double* b = backward(n, 0);
    const double* g = potential(n, 0);
    double* ar = scratch.r_alpha.data();
    double* br = scratch.r_beta.data();
    // First-order forward: ar_t = g_t * (ar_{t-1} M + a_{t-1} (M .* V)) + a_t * vs_t.
    for (std::uint32_t j = 0; j < L; ++j) ar[j] = a[j] * (v_start[j] + vs[j]);
    for (std::size_t t = 1; t < T; ++t) {
      const double* ar_prev = ar + (t - 1) * L;
      const double* a_prev = a + (t - 1) * L;
      double* ar_t = ar + t * L;
      std::fill(ar_t, ar_t + L, 0.0);
      for (std::uint32_t i = 0; i < L; ++i) {
        const double ri = ar_prev[i], ai = a_prev[i];
        const double* m_row = tables_.transition.data() + std::size_t{i} * L;
        const double* mv_row = mv + std::size_t{i} * L;
        for (std::uint32_t j = 0; j < L; ++j) ar_t[j] += ri * m_row[j] + ai * mv_row[j];
      }
      const double* g_t = g + t * L;
      const double* a_t = a + t * L;
      const double* vs_t = vs + t * L;
      for (std::uint32_t j = 0; j < L; ++j) ar_t[j] = g_t[j] * ar_t[j] + a_t[j] * vs_t[j];
    }
    // E[r] under p(y | x): the whole-path first-order sum over the partition function.
    double expected_r = 0;
    {
      const std::size_t last = (T - 1) * L;
      for (std::uint32_t j = 0; j < L; ++j) expected_r += (ar[last + j] + a[last + j] * v_end[j]) * b[last + j];
      for (std::uint32_t j = 0; j < L; ++j) br[last + j] = b[last + j] * v_end[j];
    }
    // First-order backward, and the pair terms: R{P(y_t=i, y_t+1=j)} / M_ij summed into q
    // (the M .* V .* pair-marginal term is added once, in multiply()).
    for (std::size_t t = T - 1; t-- > 0;) {
      const double* g_next = g + (t + 1) * L;
      const double* b_next = b + (t + 1) * L;
      const double* br_next = br + (t + 1) * L;
      const double* vs_next = vs + (t + 1) * L;
      for (std::uint32_t j = 0; j < L; ++j) {
        tmp[j] = g_next[j] * b_next[j];
        r_tmp[j] = g_next[j] * (br_next[j] + vs_next[j] * b_next[j]);
      }
      double* br_t = br + t * L;
      std::fill(br_t, br_t + L, 0.0);
      for (std::uint32_t j = 0; j < L; ++j) {
        const double tj = tmp[j], rj = r_tmp[j];
        const double* m_column = m_t + std::size_t{j} * L;
        const double* mv_column = mv_t + std::size_t{j} * L;
        for (std::uint32_t i = 0; i < L; ++i) br_t[i] += m_column[i] * rj + mv_column[i] * tj;
      }
      for (std::uint32_t j = 0; j < L; ++j) r_tmp[j] -= expected_r * tmp[j];
      const double* ar_t = ar + t * L;
      const double* a_t = a + t * L;
      for (std::uint32_t i = 0; i < L; ++i) {
        const double ri = ar_t[i], ai = a_t[i];
        double* q_row = q + std::size_t{i} * L;
        for (std::uint32_t j = 0; j < L; ++j) q_row[j] += ri * tmp[j] + ai * r_tmp[j];
      }
    }
    // R{P(y_t = j)} into ar (no longer needed), then the state, START and END features.
    for (std::size_t k = 0; k < T * L; ++k) ar[k] = ar[k] * b[k] + a[k] * (br[k] - b[k] * expected_r);
    for (std::size_t t = 0; t < T; ++t) {
      const double* dp = ar + t * L;
      for (auto k = view.item_begin[t] - view.item_begin[0]; k < view.item_begin[t + 1] - view.item_begin[0]; ++k) {
        const std::uint32_t attribute = view.attribute_ids[k];
        const double x = view.values ? view.values[k] : 1.0;
        for (std::uint32_t f = begin[attribute]; f < begin[attribute + 1]; ++f) out[f] += x * dp[label[f]];
      }
    }
    const double* first = ar;
    const double* last = ar + (T - 1) * L;
    for (std::uint32_t j = 0; j < L; ++j) {
      out[index_.start_offset() + j] += first[j];
      out[index_.end_offset() + j] += last[j];
    }
  }
}

void ChainHessian::multiply(std::span<const double> v, std::span<double> hv) {
  const std::uint32_t L = index_.label_count;
  const std::size_t F = index_.feature_count();
  std::copy(v.begin(), v.end(), v_masked_.begin());
  for (const auto f : disabled_) v_masked_[f] = 0;
  const double* v_transition = v_masked_.data() + index_.transition_offset();
  for (std::uint32_t i = 0; i < L; ++i)
    for (std::uint32_t j = 0; j < L; ++j) {
      const double x = tables_.transition[std::size_t{i} * L + j] * v_transition[std::size_t{i} * L + j];
      r_transition_[std::size_t{i} * L + j] = x;
      r_transition_transposed_[std::size_t{j} * L + i] = x;
    }
  run_reduction_blocks(blocks_.size(), threads_, [&](std::size_t b, unsigned worker) {
    product_block(blocks_[b], v_masked_, scratch_[worker]);
  });
  std::fill(hv.begin(), hv.end(), 0.0);
  for (const auto& block : blocks_) {
    const double* p = block.product.data();
    for (std::size_t f = 0; f < F; ++f) hv[f] += p[f];
  }
  double* h_transition = hv.data() + index_.transition_offset();
  for (std::size_t k = 0; k < std::size_t{L} * L; ++k)
    h_transition[k] = tables_.transition[k] * h_transition[k] + r_transition_[k] * pair_sums_[k];
  for (std::size_t f = 0; f < F; ++f) hv[f] += 2.0 * c2_ * v_masked_[f];
  for (const auto f : disabled_) hv[f] = 0;
}

}  // namespace explica::crf
