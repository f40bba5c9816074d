#include "crf/chain_objective.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

namespace explica::crf {

std::vector<ReductionBlock> reduction_blocks(const Dataset& data, std::span<const std::uint32_t> sequences) {
  std::uint64_t items = 0;
  for (const auto s : sequences) items += data.sequence_length(s);
  std::vector<ReductionBlock> blocks(kReductionBlocks);
  const std::size_t count = blocks.size();
  std::size_t position = 0;
  std::uint64_t running = 0;
  for (std::size_t b = 0; b < count; ++b) {
    blocks[b].first = position;
    const std::uint64_t target = items * (b + 1) / count;
    while (position < sequences.size() && (running < target || b + 1 == count)) {
      running += data.sequence_length(sequences[position]);
      ++position;
    }
    blocks[b].last = position;
  }
  return blocks;
}

void run_reduction_blocks(std::size_t blocks, unsigned threads, const std::function<void(std::size_t, unsigned)>& work) {
  threads = static_cast<unsigned>(std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(1, blocks)));
  // Each worker takes the next block not yet taken, rather than a fixed share, so that a worker
  // thread waiting for a core (a busy machine) does not leave the calling thread idle at the
  // join.  Which worker sums a block does not change its sums.  (Not shown to be faster: at load
  // 4-5 on 2 cores, two-thread runs of the 15,000-sample corpus took 31-33 wall s either way.)
  std::atomic<std::size_t> next{0};
  auto worker = [&](unsigned id) {
    for (std::size_t b = next.fetch_add(1, std::memory_order_relaxed); b < blocks;
         b = next.fetch_add(1, std::memory_order_relaxed))
      work(b, id);
  };
  if (threads == 1) {
    worker(0);
    return;
  }
  std::vector<std::jthread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
}

void run_each(std::size_t count, unsigned threads, const std::function<void(std::size_t, unsigned)>& work) {
  threads = std::max(1u, threads);
  std::atomic<std::size_t> next{0};
  // Chunks of a few dozen chains keep the counter off the profile.
  constexpr std::size_t kChunk = 32;
  auto worker = [&](unsigned id) {
    for (;;) {
      const std::size_t first = next.fetch_add(kChunk, std::memory_order_relaxed);
      if (first >= count) return;
      for (std::size_t i = first; i < std::min(count, first + kChunk); ++i) work(i, id);
    }
  };
  if (threads == 1) {
    worker(0);
    return;
  }
  std::vector<std::jthread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
}

ChainSums::ChainSums(const Dataset& data, std::vector<std::uint32_t> sequences, const FeatureIndex& index, double c2,
                     unsigned threads, std::vector<std::uint32_t> disabled)
    : data_(data),
      sequences_(std::move(sequences)),
      index_(index),
      c2_(c2),
      threads_(std::max(1u, threads)),
      disabled_(std::move(disabled)) {}

ChainObjective::ChainObjective(const Dataset& data, std::vector<std::uint32_t> sequences, const FeatureIndex& index,
                               double c2, unsigned threads, std::vector<std::uint32_t> disabled)
    : ChainSums(data, std::move(sequences), index, c2, threads, std::move(disabled)), kernels_(index_) {
  const std::uint32_t L = index_.label_count;
  observed_.assign(index_.feature_count(), 0.0);
  std::size_t longest = 0;
  std::vector<std::uint32_t> ids;
  if (kernels_.coded()) {
    code_offset_.reserve(sequences_.size() + 1);
    std::uint64_t occurrences = 0;
    for (const auto s : sequences_) occurrences += data_.sequence_occurrences(s);
    codes_.reserve(occurrences);
  }
  for (const auto s : sequences_) {
    const auto first = data_.sequence_begin[s], last = data_.sequence_begin[s + 1];
    longest = std::max<std::size_t>(longest, last - first);
    data_.decode_attributes(s, ids);
    if (kernels_.coded()) {
      code_offset_.push_back(codes_.size());
      for (const std::uint32_t a : ids) codes_.push_back(kernels_.code(a));
    }
    const double* values = data_.sequence_value_data(s);
    const std::uint64_t origin = data_.item_begin[first];
    for (auto i = first; i < last; ++i) {
      const std::uint32_t y = data_.item_labels[i];
      for (auto k = data_.item_begin[i] - origin; k < data_.item_begin[i + 1] - origin; ++k) {
        const auto f = index_.state_feature(ids[k], y);
        if (f >= 0) observed_[static_cast<std::size_t>(f)] += values ? values[k] : 1.0;
      }
      if (i == first) observed_[index_.start_offset() + y] += 1;
      else observed_[index_.transition_offset() + std::size_t{data_.item_labels[i - 1]} * L + y] += 1;
      if (i + 1 == last) observed_[index_.end_offset() + y] += 1;
    }
  }
  if (kernels_.coded()) code_offset_.push_back(codes_.size());
  const auto cut = reduction_blocks(data_, sequences_);
  blocks_.resize(cut.size());
  for (std::size_t b = 0; b < cut.size(); ++b) {
    blocks_[b].first = cut[b].first;
    blocks_[b].last = cut[b].last;
    blocks_[b].gradient.assign(index_.feature_count(), 0.0);
    blocks_[b].dense.resize(kernels_.dense_size());
  }
  workspaces_.resize(threads_);
  for (auto& ws : workspaces_) ws.reserve(longest, L);
  if (threads_ > kReductionBlocks) {
    std::size_t items = 0;
    item_offset_.reserve(sequences_.size());
    for (const auto s : sequences_) {
      item_offset_.push_back(items);
      items += data_.sequence_length(s);
    }
    chain_alpha_.resize(items * L);
    chain_next_factor_.resize(items * L);
    chain_marginals_.resize(items * L);
    chain_log_z_.resize(sequences_.size());
  }
}

SequenceView ChainObjective::view_of(std::size_t n, Workspace& ws) const {
  if (!kernels_.coded()) return sequence_view(data_, sequences_[n], ws.attribute_ids);
  const std::size_t s = sequences_[n];
  const auto first = data_.sequence_begin[s];
  const auto length = data_.sequence_begin[s + 1] - first;
  return SequenceView{std::span<const std::uint64_t>(data_.item_begin).subspan(first, length + 1),
                      codes_.data() + code_offset_[n], data_.sequence_value_data(s)};
}

void ChainObjective::add_start_end_expectations(std::size_t T, const double* marginals, double* g) const {
  const std::uint32_t L = index_.label_count;
  const double* first = marginals;
  const double* last = marginals + (T - 1) * L;
  for (std::uint32_t j = 0; j < L; ++j) {
    g[index_.start_offset() + j] += first[j];
    g[index_.end_offset() + j] += last[j];
  }
}

void ChainObjective::run_chain(std::size_t n, std::span<const double> w, const TransitionTables& tables,
                               Workspace& ws) {
  const std::uint32_t L = index_.label_count;
  const SequenceView view = view_of(n, ws);
  const std::size_t T = view.length();
  kernels_.scores(w, view, ws.scores.data());
  chain_log_z_[n] = forward_backward(tables, T, ws);
  const auto row = static_cast<std::ptrdiff_t>(item_offset_[n] * L);
  const auto cells = static_cast<std::ptrdiff_t>(T * L);
  std::copy(ws.alpha.begin(), ws.alpha.begin() + cells, chain_alpha_.begin() + row);
  std::copy(ws.marginals.begin(), ws.marginals.begin() + cells, chain_marginals_.begin() + row);
  if (T > 1) std::copy(ws.next_factor.begin(), ws.next_factor.begin() + cells - L, chain_next_factor_.begin() + row);
}

void ChainObjective::sum_block(Block& block, Workspace& ws) const {
  // Exactly run_block's additions in run_block's order, from the kept chains.
  const std::uint32_t L = index_.label_count;
  std::fill(block.gradient.begin(), block.gradient.end(), 0.0);
  std::fill(block.dense.begin(), block.dense.end(), 0.0);
  block.log_z = 0;
  double* g = block.gradient.data();
  std::span<double> pair_sums(g + index_.transition_offset(), std::size_t{L} * L);
  for (std::size_t n = block.first; n < block.last; ++n) {
    const SequenceView view = view_of(n, ws);
    const std::size_t T = view.length();
    if (T == 0) continue;
    const std::size_t row = item_offset_[n] * L;
    block.log_z += chain_log_z_[n];
    add_pair_marginal_sums(L, T, chain_alpha_.data() + row, chain_next_factor_.data() + row, pair_sums);
    kernels_.add_expectations(view, chain_marginals_.data() + row, g, block.dense.data());
    add_start_end_expectations(T, chain_marginals_.data() + row, g);
  }
  kernels_.gather(block.dense.data(), g);
}

void ChainObjective::run_block(Block& block, std::span<const double> w, const TransitionTables& tables,
                               Workspace& ws) const {
  const std::uint32_t L = index_.label_count;
  std::fill(block.gradient.begin(), block.gradient.end(), 0.0);
  std::fill(block.dense.begin(), block.dense.end(), 0.0);
  block.log_z = 0;
  double* g = block.gradient.data();
  std::span<double> pair_sums(g + index_.transition_offset(), std::size_t{L} * L);
  for (std::size_t n = block.first; n < block.last; ++n) {
    const SequenceView view = view_of(n, ws);
    const std::size_t T = view.length();
    if (T == 0) continue;
    kernels_.scores(w, view, ws.scores.data());
    block.log_z += forward_backward(tables, T, ws, pair_sums);
    kernels_.add_expectations(view, ws.marginals.data(), g, block.dense.data());
    add_start_end_expectations(T, ws.marginals.data(), g);
  }
  kernels_.gather(block.dense.data(), g);
}

double ChainObjective::evaluate(std::span<const double> w, std::span<double> gradient) {
  const TransitionTables tables = make_transition_tables(index_, w);
  kernels_.set_weights(w);
  if (threads_ <= kReductionBlocks) {
    run_reduction_blocks(blocks_.size(), threads_, [&](std::size_t b, unsigned worker) {
      run_block(blocks_[b], w, tables, workspaces_[worker]);
    });
  } else {
    run_each(sequences_.size(), threads_,
             [&](std::size_t n, unsigned worker) { run_chain(n, w, tables, workspaces_[worker]); });
    run_reduction_blocks(blocks_.size(), threads_, [&](std::size_t b, unsigned worker) { sum_block(blocks_[b], workspaces_[worker]); });
  }
  const std::size_t F = index_.feature_count();
  const std::uint32_t L = index_.label_count;
  double log_z = 0;
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (const auto& block : blocks_) {
    log_z += block.log_z;
    const double* g = block.gradient.data();
    for (std::size_t f = 0; f < F; ++f) gradient[f] += g[f];
  }
  // The blocks summed pair marginals without the transition factor; apply it once here.
  for (std::size_t k = 0; k < std::size_t{L} * L; ++k) gradient[index_.transition_offset() + k] *= tables.transition[k];
  double observed_score = 0, norm2 = 0;
  for (std::size_t f = 0; f < F; ++f) {
    observed_score += w[f] * observed_[f];
    norm2 += w[f] * w[f];
    gradient[f] += 2.0 * c2_ * w[f] - observed_[f];
  }
  for (const auto f : disabled_) gradient[f] = 0;
  return log_z - observed_score + c2_ * norm2;
}

}  // namespace explica::crf
