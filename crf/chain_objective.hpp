#pragma once
// The training objective of a linear-chain CRF over a set of sequences:
//   f(w) = sum over sequences of -log p(y | x; w)  +  c2 * ||w||^2     (CRFsuite's definition)
//   grad = E_model[features] - observed features  +  2 * c2 * w
// The L1 term of OWL-QN is not part of f; the optimiser adds it (crf/quasi_newton.hpp).
//
// Parallel and deterministic: sequences are cut into fixed, item-balanced reduction blocks
// (max(4, threads) of them); each block's sums are computed by whichever thread takes it and the
// blocks are added in block order.  For 1 to 4 threads the block cut is the same, so f and its
// gradient (and so the trained model) are bit-identical for any thread count up to 4.
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "crf/chain_inference.hpp"
#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"

namespace explica::crf {

// The fixed reduction blocks of the parallel sums over sequences (shared by ChainObjective and
// ChainHessian): max(4, threads) contiguous ranges [first, last) of `sequences`, cut where the
// running item count reaches (b+1)/B of the total.
struct ReductionBlock {
  std::size_t first = 0, last = 0;
};
std::vector<ReductionBlock> reduction_blocks(const Dataset& data, std::span<const std::uint32_t> sequences,
                                             unsigned threads);
// Runs work(b, worker) for every block b < blocks, block b on worker b % threads (worker 0 is the
// calling thread).  Workers write only their blocks' sums, which the caller adds in block order.
void run_reduction_blocks(std::size_t blocks, unsigned threads, const std::function<void(std::size_t, unsigned)>& work);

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
    double log_z = 0;
  };
  void run_block(Block& block, std::span<const double> w, const TransitionTables& tables, Workspace& ws) const;

  std::vector<double> observed_;
  std::vector<Block> blocks_;
  std::vector<Workspace> workspaces_;
};

}  // namespace explica::crf
