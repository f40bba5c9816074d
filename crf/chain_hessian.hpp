#pragma once
// Exact Hessian-vector products of the CRF training objective (crf/chain_objective.hpp):
//   H v = sum over sequences of Cov_{p(y|x;w)}[Phi(x, y)] v  +  2 c2 v,
// the directional derivative of the expected feature counts along v (Pearlmutter's R-operator).
// Per chain it runs a first-order "expectation semiring" forward-backward: beside the forward
// and backward vectors a_t, b_t of the scaled recursions it carries ar_t (sum over prefixes of
// potential x r(prefix)) and br_t (the same over suffixes), r being the score of a path under v.
// Then R{P(y_t = j)} = ar_t(j) b_t(j) + a_t(j) br_t(j) - P(y_t = j) E[r], and likewise for the
// pair marginals.  Both use the per-item scaling of forward-backward, so long chains neither
// overflow nor underflow.
//
//   ChainHessian hessian(data, sequences, index, c2, threads, disabled);
//   hessian.set_point(w);            // forward-backward at w, kept for the products below
//   hessian.multiply(v, hv);         // hv = H(w) v, as often as CG wants
//
// Same reduction blocks as ChainObjective (kReductionBlocks = 4 item-balanced blocks whatever the
// threads, summed in block order), so products are the same bits for any thread count; the
// blocks are the unit of work, so at most four threads take part (more are not used).  `disabled` features have zero rows
// and columns: their entries of v are ignored and of H v are 0 (the c2 term included).
//
// Memory: set_point keeps a_t, b_t and exp(scores)/normaliser of every item (3 x items x labels
// doubles; 117 MB on CoNLL-2000), so that each product costs the two first-order passes only.
#include <cstdint>
#include <span>
#include <vector>

#include "crf/chain_inference.hpp"
#include "crf/chain_objective.hpp"
#include "crf/dataset.hpp"
#include "crf/feature_index.hpp"

namespace explica::crf {

class ChainHessian : public ChainSums {
 public:
  ChainHessian(const Dataset& data, std::vector<std::uint32_t> sequences, const FeatureIndex& index, double c2,
               unsigned threads, std::vector<std::uint32_t> disabled = {});
  // Runs forward-backward at w and keeps what the products and the preconditioner need.
  void set_point(std::span<const double> w);
  // hv = H(w) v at the point of the last set_point.
  void multiply(std::span<const double> v, std::span<double> hv);

  // The point's quantities, for the Fisher preconditioner (crf/sparse_fisher_preconditioner.hpp).
  // Sequence n is sequences()[n]; its item t has P(y_t = j) = forward(n, t)[j] * backward(n, t)[j]
  // and P(y_t = i, y_{t+1} = j) = forward(n, t)[i] * tables().transition[i*L + j] *
  // potential(n, t + 1)[j] * backward(n, t + 1)[j].
  const TransitionTables& tables() const { return tables_; }
  const double* forward(std::size_t n, std::size_t t) const { return alpha_.data() + row(n, t); }
  const double* backward(std::size_t n, std::size_t t) const { return beta_.data() + row(n, t); }
  const double* potential(std::size_t n, std::size_t t) const { return potential_.data() + row(n, t); }

 private:
  struct Block {
    std::size_t first = 0, last = 0;  // range in sequences_ (crf/chain_objective.hpp reduction_blocks)
    std::vector<double> product;      // this block's part of H v (pairs not yet times the transition factor)
    std::vector<double> pair_sums;    // set_point: sum of pair marginals / transition factor, L x L
  };
  // Scratch of one worker thread: R-scores, first-order forward and backward vectors.
  struct Scratch {
    Workspace ws;
    std::vector<double> r_scores, r_alpha, r_beta, tmp, r_tmp;
  };
  std::size_t row(std::size_t n, std::size_t t) const { return (item_offset_[n] + t) * index_.label_count; }
  void point_block(Block& block, std::span<const double> w, Scratch& scratch);
  void product_block(Block& block, std::span<const double> v, Scratch& scratch) const;

  std::vector<std::size_t> item_offset_;  // first cached item of sequences_[n]
  std::vector<Block> blocks_;
  std::vector<Scratch> scratch_;
  TransitionTables tables_;
  std::vector<double> alpha_, beta_, potential_;  // items x L: a_t, b_t, exp(score - max) / normaliser
  std::vector<double> pair_sums_;                 // L x L, block-order sum of Block::pair_sums
  std::vector<double> v_masked_;                  // v with disabled entries zeroed
  std::vector<double> r_transition_;              // [i*L + j] = transition[i*L + j] * v_transition[i*L + j]
  std::vector<double> r_transition_transposed_;   // the same at [j*L + i]
};

}  // namespace explica::crf
