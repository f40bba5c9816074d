#pragma once
// The CG preconditioner of the trust-region Newton trainer: a sparse local Gauss-Newton/Fisher
// matrix of the CRF objective, factored with SuiteSparse CHOLMOD.
//
//   M = 2 c2 I + kFisherWeight * G,
//   G = sum over items t, attributes a of t:  x_ta^2 (diag(mu_t) - mu_t mu_t')  restricted to a's labels
//     + sum over sequences: the same for START (first item) and END (last item)
//     + sum over positions: diag(xi_t) - xi~_t xi~_t'  on the transition features,
// mu_t the label marginals of item t, xi_t the pair marginals of positions (t, t+1) (xi~_t: the
// entries >= 0.02 of xi_t).  Every term of G is a covariance of indicator features restricted to
// a subset of one categorical variable, so G is positive semi-definite and M positive definite;
// disabled features get a 1 on the diagonal and nothing else.  G is the Hessian's data part
// H - 2 c2 I block-diagonalised by attribute and without the correlations across items, so it
// is exact for chains of length 1 with one attribute per item and no START/END features.  See the
// .cpp for why there are no cross-attribute blocks and why G is damped by kFisherWeight.
//
//   SparseFisherPreconditioner m(hessian);  // pattern + cholmod_analyze, once
//   hessian.set_point(w); m.factorize();    // assemble M at w, cholmod_factorize
//   m.solve(r, z);                          // z = M^-1 r (cholmod_solve2, workspace reused)
//
// Deterministic: assembly is sequential in sequence order, the factorization is CHOLMOD's
// simplicial LDL' (no multithreaded BLAS), so the same point gives the same bytes on any
// thread count.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "crf/chain_hessian.hpp"

namespace explica::crf {

class SparseFisherPreconditioner {
 public:
  struct Statistics {
    std::size_t dimension = 0;
    std::size_t matrix_nonzeros = 0;   // stored entries of M (lower triangle with the diagonal)
    double factor_nonzeros = 0;        // nnz(L) from cholmod_analyze (= matrix_nonzeros: no fill-in)
    std::size_t transition_block = 0;  // enabled transition features in the dense transition block (0: diagonal)
    int factorizations = 0;
    double analyze_seconds = 0, assemble_seconds = 0, factorize_seconds = 0;  // CPU, cumulative
  };

  // Builds M's pattern from the Hessian's data, features and disabled set, and analyses it.
  explicit SparseFisherPreconditioner(const ChainHessian& hessian);
  ~SparseFisherPreconditioner();
  SparseFisherPreconditioner(const SparseFisherPreconditioner&) = delete;
  SparseFisherPreconditioner& operator=(const SparseFisherPreconditioner&) = delete;

  // Assembles M at the Hessian's current point (after its set_point) and factors it.
  void factorize();
  // z = M^-1 r.  Requires factorize().
  void solve(std::span<const double> r, std::span<double> z);
  // y = M x (tests, diagnostics).  Requires factorize().
  void multiply(std::span<const double> x, std::span<double> y);
  const Statistics& statistics() const { return statistics_; }

  // G's weight in M: LIBLINEAR's alpha_pcg (Hsia, Chiang & Lin 2018 mix their diagonal
  // preconditioner with the identity the same way, M = (1 - a) I + a diag(H)).
  static constexpr double kFisherWeight = 0.01;
  // The transition block is dense over the enabled transitions up to this many (L = 32 with all
  // transitions); beyond it only its diagonal is kept, so M stays small for large label sets.
  static constexpr std::size_t kMaxDenseTransitions = 1024;
  // Pair marginals below this are left out of the off-diagonal transition terms (see above).
  static constexpr double kPairThreshold = 0.02;

 private:
  struct Cholmod;
  void assemble();

  const ChainHessian& hessian_;
  std::unique_ptr<Cholmod> cholmod_;
  std::vector<char> disabled_;                            // per feature
  std::vector<std::int32_t> enabled_transitions_;         // transition ids k (feature S + k), ascending
  std::vector<std::int32_t> transition_position_;         // k -> position in enabled_transitions_, or -1
  std::vector<std::int32_t> enabled_start_, enabled_end_;  // label ids whose START / END feature is enabled
  std::vector<double> mu_, xi_;                           // scratch: L, enabled transitions
  std::vector<std::int32_t> kept_;                        // scratch: positions of kept pair marginals
  Statistics statistics_;
};

// What cholmod_analyze predicts for the alternative with cross-attribute blocks: M's pattern
// would be that of A A' with A the feature x item incidence (feature p, item t) whenever p's
// attribute occurs in item t; analysed with COLAMD without forming A A'.
struct CrossAttributeFillIn {
  std::size_t features = 0;
  std::size_t incidence_nonzeros = 0;  // nnz(A)
  double factor_nonzeros = 0;          // predicted nnz(L)
  double factor_flops = 0;             // predicted flops of one factorization
  double analyze_seconds = 0;
};
CrossAttributeFillIn analyze_cross_attribute_fill_in(const Dataset& data, std::span<const std::uint32_t> sequences,
                                                     const FeatureIndex& index);

}  // namespace explica::crf
