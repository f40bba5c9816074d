#pragma once
// Which plan should a person label next?  Uncertainty sampling for a linear-chain CRF with a
// density weight (Settles & Craven 2008, "An Analysis of Active Learning Strategies for Sequence
// Labeling Tasks", EMNLP: sequence entropy, least confidence, margin; information density), shared
// by `explica serve --order uncertainty` (pipelines/serve/plan_order.hpp) and the
// select_for_labeling stage (stages/select_for_labeling.hpp), so the page and its simulation rank
// plans by the same numbers.
//
// φ(x), how unsure the model is of plan x's labels (higher: less sure):
//   entropy           token entropy: the mean over x's items (a_0 .. a_N) of the entropy (nats) of
//                     the item's marginal P(y_t | x).  Per item, not summed: the cost of a plan to
//                     a person is its length, and a summed entropy would pick the longest plans
//                     first (Settles & Craven's "total token entropy"); the mean asks where each
//                     label teaches the most.
//   least_confidence  1 − P(y* | x), y* the Viterbi path.
//   margin            1 − (P(y*₁ | x) − P(y*₂ | x)), the two best paths (2-best Viterbi below).
//   least_confidence and margin are whole-sequence probabilities, as in the paper, and so favour
//   long plans; that is theirs, kept, and the reason entropy is the default.
// Density (information density, Settles & Craven §3.4): ID(x) = φ(x) × (mean_u sim(x, u))^β,
// sim the cosine of the two plans' attribute vectors (the sum over a plan's items of its
// attribute values: what the CRF observes), u over a reference sample of the pool (every plan
// when it has at most `max_reference`, else a seeded sample of that many: O(n × reference) work,
// bounded).  A plan unlike the others (an outlier the model is unsure of because it is odd) then
// scores lower than an equally uncertain typical one.  β = 0: uncertainty alone.  The density
// does not depend on the model, so it is computed once per pool.
// Ties (equal scores): the earlier plan in the pool's order.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/model.hpp"

namespace explica::stages {

enum class UncertaintyMeasure { entropy, least_confidence, margin };

// "entropy" | "least_confidence" | "margin"; throws std::invalid_argument naming them.
UncertaintyMeasure parse_uncertainty_measure(std::string_view name);
std::string uncertainty_measure_name(UncertaintyMeasure measure);
std::vector<std::string> uncertainty_measure_names();

// φ(x) of one encoded sequence (model ids); 0 for an empty sequence.
double sequence_uncertainty(const crf::Model& model, const crf::EncodedSequence& sequence, UncertaintyMeasure measure);

// The scores of the two best label paths of `sequence` (unnormalised log potentials, the first
// the Viterbi score); the second is -inf when there is only one path.
std::pair<double, double> two_best_path_scores(const crf::Model& model, const crf::EncodedSequence& sequence);

inline constexpr std::size_t kDefaultDensityReference = 500;

// Each sequence's mean cosine similarity to the reference plans of `data` (itself excluded), in
// [0, 1]; see the header comment.  `seed` picks the reference sample when it is needed.
std::vector<double> pool_density(const crf::Dataset& data, std::size_t max_reference = kDefaultDensityReference,
                                 std::uint64_t seed = 1);

struct RankedPlan {
  std::uint32_t sequence = 0;  // index in the pool
  double score = 0;            // uncertainty × density^β
  double uncertainty = 0;
  double density = 1;
};

// φ and the score of each of `candidates` (sequence indices of `pool`, whose attribute names the
// model reads), highest score first, ties by index.  `density` holds one value per pool sequence
// (pool_density), or is empty for β = 0.  `threads` workers (0 = one per core); the same
// ranking for any count.
std::vector<RankedPlan> rank_by_uncertainty(const crf::Model& model, const crf::Dataset& pool,
                                            std::span<const std::uint32_t> candidates, UncertaintyMeasure measure,
                                            std::span<const double> density, double beta, unsigned threads = 1);

}  // namespace explica::stages
