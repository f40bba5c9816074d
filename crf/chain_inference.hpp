#pragma once
// Inference on one linear chain: state scores (the sparse kernel X * W), scaled
// forward-backward (log partition, label marginals, pair marginals) and Viterbi.
//
// Stability: forward vectors are renormalised at every item and state scores are shifted by
// their per-item maximum before exponentiation, so sequences of any length neither overflow
// nor underflow (log Z is accumulated in log space).
//
// All functions are reentrant: a Workspace holds the scratch memory of one caller (one thread),
// TransitionTables is read-only once built and may be shared by any number of threads.
#include <cstdint>
#include <span>
#include <vector>

#include "crf/feature_index.hpp"

namespace explica::crf {

// A view of consecutive items in CSR form: item t's attributes are
// attribute_ids[item_begin[t] - item_begin[0] .. item_begin[t+1] - item_begin[0]), values
// likewise (values == nullptr: all 1).  The pointers are the sequence's first attribute.
struct SequenceView {
  std::span<const std::uint64_t> item_begin;  // length + 1 entries (offsets of any origin)
  const std::uint32_t* attribute_ids = nullptr;
  const double* values = nullptr;
  std::size_t length() const { return item_begin.empty() ? 0 : item_begin.size() - 1; }
};

// Sequence `sequence` of a data set, its attribute ids decoded into `ids` (the caller's buffer,
// one per thread; the view is valid while both live and `ids` is untouched).
SequenceView sequence_view(const Dataset& data, std::size_t sequence, std::vector<std::uint32_t>& ids);

// Transition weights in the forms the recursions want, computed once per weight vector.
struct TransitionTables {
  std::uint32_t labels = 0;
  std::vector<double> log_transition;             // [i*L + j]
  std::vector<double> log_transition_transposed;  // [j*L + i]
  // log_transition with rows padded to a multiple of eight labels (-inf past L), [i*stride + j]:
  // the Viterbi step reads eight labels a vector without a scalar tail.
  std::uint32_t padded_stride = 0;
  std::vector<double> log_transition_padded;
  std::vector<double> transition;                 // exp, [i*L + j]
  std::vector<double> transition_transposed;      // exp, [j*L + i]
  // transition and transition_transposed with rows padded to a multiple of four labels (+0.0
  // past L), [i*quad_stride + j]: forward-backward keeps a row of labels in vector registers.
  std::uint32_t quad_stride = 0;
  std::vector<double> transition_quads, transition_transposed_quads;
  std::vector<double> log_start, log_end, start, end;
};

TransitionTables make_transition_tables(const FeatureIndex& index, std::span<const double> weights);
// Refills `tables` (reusing its memory) for weights * scale, for the online trainers, whose
// weights change after every sequence.  exponentials = false fills only what Viterbi reads
// (the log tables), not the exp tables forward-backward needs.  Scale 1 gives the bits of
// make_transition_tables.
void update_transition_tables(TransitionTables& tables, const FeatureIndex& index, std::span<const double> weights,
                              double scale = 1.0, bool exponentials = true);

struct Workspace {
  std::vector<double> scores;       // T x L state scores
  std::vector<double> exp_scores;   // T x L, exp(score - row max)
  std::vector<double> row_max;      // T
  std::vector<double> alpha;        // T x L, normalised forward vectors
  std::vector<double> beta;         // T x L, scaled backward vectors
  std::vector<double> norm;         // T, forward normalisers
  std::vector<double> marginals;    // T x L, P(y_t = j)
  std::vector<double> next_factor;  // (T-1) x L, row t: exp_score(t+1) * beta(t+1) / norm(t+1)
  std::vector<double> scratch;      // L
  std::vector<std::uint32_t> backpointers;  // T x L
  std::vector<std::uint32_t> ranges;        // the training objective's per-chain feature ranges
  std::vector<std::uint32_t> attribute_ids; // a data set sequence's decoded ids (sequence_view)
  void reserve(std::size_t length, std::uint32_t labels);
};

// scores[t*L + y] = sum over item t's attributes a of value * w[feature (a, y)].
void compute_state_scores(const FeatureIndex& index, std::span<const double> weights, const SequenceView& sequence,
                          std::span<double> scores);

// Runs forward-backward on ws.scores (already computed, length T) and returns log Z.  Fills
// ws.marginals; when pair_marginal_sums is not empty (size L*L), adds to entry i*L+j the sum
// over t of P(y_t = i, y_{t+1} = j) divided by exp(transition weight i->j) — the caller
// multiplies by the transition table once for many sequences (see chain_objective.cpp).
double forward_backward(const TransitionTables& tables, std::size_t length, Workspace& ws,
                        std::span<double> pair_marginal_sums_unscaled = {});

// What forward_backward adds to pair_marginal_sums_unscaled, from a chain's forward vectors
// (ws.alpha) and backward factors (ws.next_factor), length T: for t = T-2 down to 0, entry
// i*L+j += alpha[t*L+i] * next_factor[t*L+j].  Separate so that a caller may run the chains in
// one order and add their pair sums in another (crf/chain_objective.cpp, many threads) and
// still get the same bits.
void add_pair_marginal_sums(std::uint32_t labels, std::size_t length, const double* alpha, const double* next_factor,
                            std::span<double> pair_marginal_sums_unscaled);

// Log Z only (forward pass), on ws.scores.
double log_partition(const TransitionTables& tables, std::size_t length, Workspace& ws);

// One Viterbi step: next[j] = scores_row[j] + max_i (previous[i] + log_transition[i][j]),
// back[j] = the smallest maximising i.  Shared by whole-sequence Viterbi and ChainState so that
// incremental and from-scratch decoding perform the same arithmetic.
void viterbi_step(const TransitionTables& tables, const double* previous, const double* scores_row, double* next,
                  std::uint32_t* back);
// Every version of forward_backward this CPU runs (vectors of 4 doubles; of 8 where AVX-512
// runs, which forward_backward takes when the tables' rows are a whole number of them), so
// that tests can check that they give the same bits.
using ForwardBackwardFunction = double (*)(const TransitionTables&, std::size_t, Workspace&, std::span<double>);
std::vector<ForwardBackwardFunction> forward_backward_versions();

using ViterbiStepFunction = void (*)(const TransitionTables&, const double*, const double*, double*, std::uint32_t*);
// Every compiled version of viterbi_step that this CPU can run (SSE2, AVX2, AVX-512; the loader
// picks the widest), so that tests can check that they give the same bits.
std::vector<ViterbiStepFunction> viterbi_step_versions();
// The first Viterbi vector: start[j] + scores_row[j].
void viterbi_first(const TransitionTables& tables, const double* scores_row, double* first);
// The label maximising last[i] + end[i] (smallest on ties) and that score.
std::pair<std::uint32_t, double> viterbi_final(const TransitionTables& tables, const double* last);

// Best label sequence for ws.scores; returns its score (unnormalised log potential).
double viterbi(const TransitionTables& tables, std::size_t length, Workspace& ws, std::span<std::uint32_t> labels);

}  // namespace explica::crf
