#pragma once
// The two state-feature kernels of training, scores = X * W before forward-backward and expected
// counts += X^T * P after it, with "wide" attributes stored as dense rows (issue 26 item 2).
//
// Why: on the rover plan corpora an item has ~38 attributes whose features cover ~11 of 14
// labels, and the sparse loops (row[label[p]] += w[p], g[f] += p[label[f]]) were half of the
// training time: one scattered scalar update per (attribute, label) pair.  An attribute whose
// features cover many labels instead keeps a dense row of `stride` weights (L rounded up to four,
// +0.0 where it has no feature) and the scores kernel adds the whole row to the item's row, a
// vector of four labels at a time; the expected-count kernel adds the item's marginal row to the
// attribute's dense gradient row, and each feature's count is read out of that row at the end.
//
// Why the bits are the sparse loops' (a model must stay the same bytes whatever the kernel):
//   * scores: per label, the item's additions happen in the item's attribute order whichever
//     kernel an attribute takes (a dense or sparse attribute is applied where it occurs).  A lane
//     with no feature adds +0.0 (binary data) or 0.0 * v = +-0.0 (v finite), and x + +-0.0 == x
//     for every x but -0.0, which a row never holds: it starts at +0.0, and a round-to-nearest sum
//     is -0.0 only when both addends are.  An occurrence with a non-finite value (0 * inf is NaN)
//     takes the sparse loop.  Products are w * v as before; no FMA may contract them (the clones
//     below are SSE2 and AVX2, neither has FMA).
//   * expected counts: a feature's count gets exactly the additions it got before (its
//     attribute's occurrences, in order, from +0.0); the lanes of labels without a feature
//     collect sums nobody reads.
// Attributes with few features (CoNLL-2000's long tail of words) stay sparse: a dense row would
// cost more additions than it saves, and memory per reduction block.
#include <cstdint>
#include <span>
#include <vector>

#include "crf/chain_inference.hpp"
#include "crf/feature_index.hpp"

namespace explica::crf {

class StateKernels {
 public:
  // Which attributes get a dense row (state_kernels.cpp says why): all of them when their rows
  // take at most all_dense_bytes, else those with at least features_per_quad features for every
  // four labels.  (Tests pass other values to exercise every mix.)
  static constexpr std::size_t kAllDenseBytes = std::size_t{256} << 10;
  static constexpr std::uint32_t kFeaturesPerQuad = 1;
  // Prefetching and codes (below) where the weights and dense rows take more than prefetch_bytes.
  static constexpr std::size_t kPrefetchBytes = std::size_t{1} << 20;
  explicit StateKernels(const FeatureIndex& index, std::size_t all_dense_bytes = kAllDenseBytes,
                        std::uint32_t features_per_quad = kFeaturesPerQuad, std::size_t prefetch_bytes = kPrefetchBytes);
  // Doubles of one dense gradient (zero it before a block's first chain).
  std::size_t dense_size() const { return dense_rows_ * quads_ * 4; }
  std::size_t dense_attributes() const { return dense_rows_; }

  // Copies the state weights of the dense attributes into their rows; call once per weight
  // vector, before scores().
  void set_weights(std::span<const double> w);
  // Kernel codes: where the weights and the per-attribute slots do not stay in the caches
  // (CoNLL-2000: 3.6 MB of weights, 2.7 MB of slots, read at random), coded() is true and the
  // views given to scores() and add_expectations() hold, instead of attribute ids, their codes,
  // code(id), made once by the caller: a code carries the slot itself (a dense row, or a sparse
  // attribute's first feature and count), so no slot is read per occurrence.  The sums are the
  // same additions in the same order either way.
  bool coded() const { return coded_; }
  std::uint32_t code(std::uint32_t attribute) const;
  // The state scores of one chain, T x L into `scores`, the bits of compute_state_scores.
  void scores(std::span<const double> w, const SequenceView& view, double* scores) const;
  // Adds a chain's expected state counts (marginals T x L): sparse attributes' into g (indexed by
  // feature), dense ones' into `dense` (dense_size() doubles).
  void add_expectations(const SequenceView& view, const double* marginals, double* g, double* dense) const;
  // g[f] = the dense count of each feature f of a dense attribute (g's other entries untouched).
  void gather(const double* dense, double* g) const;

 private:
  // Per attribute, what the kernels need in one 8-byte load (one cache miss, not two): a dense
  // attribute's row (count == kDense), else its features [first, first + count) (none: count 0).
  struct Slot {
    std::uint32_t first = 0;
    std::uint32_t count = 0;
  };
  static constexpr std::uint32_t kDense = ~std::uint32_t{0};
  // A code: the top bit set and a dense row in the rest, else a count in bits 26-30 and a first
  // feature in bits 0-25.
  static constexpr std::uint32_t kDenseCode = std::uint32_t{1} << 31;
  static constexpr unsigned kCodeCountShift = 26;
  static constexpr std::uint32_t kMaxCodeCount = 31;
  static Slot slot_of_code(std::uint32_t c) {
    if (c & kDenseCode) return Slot{c & ~kDenseCode, kDense};
    return Slot{c & ((std::uint32_t{1} << kCodeCountShift) - 1), c >> kCodeCountShift};
  }
  using ScoresFunction = void (*)(const StateKernels&, const double*, const SequenceView&, double*);
  using ExpectationsFunction = void (*)(const StateKernels&, const SequenceView&, const double*, double*, double*);
  template <int V>
  friend struct StateKernelBodies;

  const FeatureIndex& index_;
  std::uint32_t quads_ = 0;        // quads a dense row: ceil(L / 4)
  std::size_t dense_rows_ = 0;
  std::vector<Slot> slots_;            // per attribute
  std::vector<std::uint8_t> labels_;   // feature_label as bytes, when L <= 32 (else empty)
  std::vector<std::uint32_t> dense_attribute_;  // per dense row: its attribute
  std::vector<std::uint64_t> lane_masks_;  // per label: quads_ x 4 lanes, ones in its lane
  std::vector<double> dense_weights_;  // dense_rows_ x quads_ x 4
  bool prefetch_ = false;  // the state weights and dense rows exceed prefetch_bytes
  bool coded_ = false;
  ScoresFunction scores_ = nullptr;
  ExpectationsFunction expectations_ = nullptr;
};

}  // namespace explica::crf
