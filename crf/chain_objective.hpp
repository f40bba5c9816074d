#pragma once
// The training objective of a linear-chain CRF over a set of sequences:
//   f(w) = sum over sequences of -log p(y | x; w)  +  c2 * ||w||^2     (CRFsuite's definition)
//   grad = E_model[features] - observed features  +  2 * c2 * w
// The L1 term of OWL-QN is not part of f; the optimiser adds it (crf/quasi_newton.hpp).
//
// Parallel and deterministic: f and its gradient (and so the trained model) are the same bits
// for any thread count.  Sequences are cut into kReductionBlocks (4) fixed, item-balanced
// reduction blocks whatever the threads; each block's sums are added sequence by sequence in
// sequence order, and the blocks are added in block order, so every sum has one order.
//   threads <= 4: each block is computed whole (chains and sums) by whichever thread takes it.
//   threads > 4:  first every chain's forward-backward runs on any thread (no sums: forward
//                 vectors, backward factors and marginals are kept per item, 3 x items x labels
//                 doubles, 117 MB on CoNLL-2000), then the four blocks' sums are added from
//                 them on four threads, in the same order as above.  The second phase uses at
//                 most four threads (about a third of the work), so by Amdahl the speed-up
//                 levels off near 8x (not measured: the build machine has 2 cores).
// Four blocks, not one per thread, because the block cut is part of the bits: it was
// max(4, threads) blocks before, so models trained with 1 to 4 threads keep their bytes.
// The state parts of each chain (scores before forward-backward, expected counts after) are
// crf/state_kernels.hpp's: wide attributes as dense rows, the same bits as the sparse loops; each
// block keeps its dense attributes' counts beside its gradient (rover: 76 kB a block).
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "crf/chain_inference.hpp"
#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"
#include "crf/state_kernels.hpp"

namespace explica::crf {

// The fixed reduction blocks of the parallel sums over sequences (shared by ChainObjective and
// ChainHessian): kReductionBlocks contiguous ranges [first, last) of `sequences`, cut where the
// running item count reaches (b+1)/B of the total.  Independent of the thread count.
inline constexpr std::size_t kReductionBlocks = 4;
struct ReductionBlock {
  std::size_t first = 0, last = 0;
};
std::vector<ReductionBlock> reduction_blocks(const Dataset& data, std::span<const std::uint32_t> sequences);
// Runs work(b, worker) for every block b < blocks on min(threads, blocks) workers, each taking the
// next block not yet taken (worker 0 is the calling thread).  Workers write only their blocks'
// sums, which the caller adds in block order.
void run_reduction_blocks(std::size_t blocks, unsigned threads, const std::function<void(std::size_t, unsigned)>& work);
// Runs work(i, worker) for every i < count on `threads` workers taking the next i as they come
// free (worker 0 is the calling thread); for work whose results do not depend on who did it.
void run_each(std::size_t count, unsigned threads, const std::function<void(std::size_t, unsigned)>& work);

// What the objective and its Hessian (crf/chain_hessian.hpp) are sums over: `sequences` of
// `data` with the features of `index`, the L2 weight c2, `threads` workers (at least 1), and the
// `disabled` features (crf/feature_index.hpp disabled_features), which are held at 0.
class ChainSums {
 public:
  ChainSums(const Dataset& data, std::vector<std::uint32_t> sequences, const FeatureIndex& index, double c2,
            unsigned threads, std::vector<std::uint32_t> disabled);
  std::size_t dimension() const { return index_.feature_count(); }
  const Dataset& data() const { return data_; }
  const FeatureIndex& index() const { return index_; }
  const std::vector<std::uint32_t>& sequences() const { return sequences_; }
  double c2() const { return c2_; }
  unsigned threads() const { return threads_; }
  const std::vector<std::uint32_t>& disabled() const { return disabled_; }

 protected:
  const Dataset& data_;
  std::vector<std::uint32_t> sequences_;
  const FeatureIndex& index_;
  double c2_;
  unsigned threads_;
  std::vector<std::uint32_t> disabled_;
};

class ChainObjective : public ChainSums {
 public:
  // `disabled` get a zero gradient, so an optimiser started with them at 0 keeps them there.
  ChainObjective(const Dataset& data, std::vector<std::uint32_t> sequences, const FeatureIndex& index, double c2,
                 unsigned threads, std::vector<std::uint32_t> disabled = {});
  // Returns f(w) and writes its gradient.
  double evaluate(std::span<const double> w, std::span<double> gradient);
  // Observed feature counts (the empirical expectation), fixed for the data.
  const std::vector<double>& observed() const { return observed_; }

 private:
  struct Block {
    std::size_t first = 0, last = 0;  // range in sequences_
    std::vector<double> gradient;      // expected counts of this block (state part and pair sums)
    std::vector<double> dense;          // the dense attributes' counts (crf/state_kernels.hpp)
    double log_z = 0;
  };
  void run_block(Block& block, std::span<const double> w, const TransitionTables& tables, Workspace& ws) const;
  // threads > kReductionBlocks: one chain's forward-backward into the per-item arrays below, and
  // a block's sums from them.
  void run_chain(std::size_t n, std::span<const double> w, const TransitionTables& tables, Workspace& ws);
  void sum_block(Block& block, Workspace& ws) const;
  // The START and END parts of one chain's expected counts (T >= 1 marginal rows) into g.
  void add_start_end_expectations(std::size_t T, const double* marginals, double* g) const;

  // Chain n's view for the kernels: its attribute ids (decoded into ws) or, where the kernels
  // take codes, its codes.
  SequenceView view_of(std::size_t n, Workspace& ws) const;

  StateKernels kernels_;  // the state scores and expected counts (dense rows for wide attributes)
  // Where kernels_.coded(): every chain's attribute codes, chain n's from code_offset_[n]
  // (CoNLL-2000: 15 MB, read in order, instead of a 2.7 MB slot table read at random).
  std::vector<std::uint32_t> codes_;
  std::vector<std::uint64_t> code_offset_;
  std::vector<double> observed_;
  std::vector<Block> blocks_;
  std::vector<Workspace> workspaces_;
  // Only for threads > kReductionBlocks (else empty): per sequences_[n], its first item row.
  std::vector<std::size_t> item_offset_;
  std::vector<double> chain_alpha_, chain_next_factor_, chain_marginals_;  // items x L
  std::vector<double> chain_log_z_;                                        // per sequence
};

}  // namespace explica::crf
