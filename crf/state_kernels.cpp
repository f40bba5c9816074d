#include "crf/state_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

// Each kernel is compiled for SSE2 (the baseline every x86-64 runs) and AVX2, and the constructor
// picks one per machine.  Not AVX-512 and not "arch=haswell": both carry FMA, which GCC (whose
// default is -ffp-contract=fast) would use to fuse w * v + acc into one rounding.  Additions and
// products only, elementwise: every version gives the same bits.  (Vectors of 8 doubles with
// AVX-512, this file compiled without contraction, were tried: the same CPU time on CoNLL-2000
// and the rover corpus, where these loops wait on loads and branches, not on additions.)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define EXPLICA_CRF_STATE_DISPATCH 1
#endif

namespace explica::crf {

namespace {

// Which attributes get a dense row.  A dense occurrence costs `quads` vector additions; a sparse
// one `quads` masked vector additions a feature (state scores) or a scattered scalar addition a
// feature (expected counts).  So every attribute is
// dense when all the dense rows fit in a few hundred kilobytes (the rover corpora: 596 x 16
// doubles, 76 kB), else those with at least one feature a quad (at most 4x padding; CoNLL-2000's
// words, with 1 to 3 of its 22 labels, stay sparse, and memory stays within 4x the state weights
// a reduction block).
constexpr std::uint32_t kMaxQuads = 8;  // L <= 32; wider label sets stay sparse throughout

}  // namespace

// Four doubles, the unit of a dense row (one AVX2 register, two SSE2 ones); Memory is a Quad in
// memory at any double's address (the rows live in std::vector<double>, 8-byte aligned).
typedef double Quad __attribute__((vector_size(32)));
typedef double MemoryQuad __attribute__((vector_size(32), aligned(8), may_alias));
typedef std::uint64_t Lanes __attribute__((vector_size(32)));
typedef std::uint64_t MemoryLanes __attribute__((vector_size(32), aligned(8), may_alias));

template <int V>
struct StateKernelBodies {
  // An occurrence's slot: decoded from its code, or read from the table by attribute id (false
  // for an attribute the features do not cover).
  template <bool Coded>
  [[gnu::always_inline]] static inline bool slot_at(const StateKernels::Slot* slots, std::size_t A, std::uint32_t id,
                                                    StateKernels::Slot& s) {
    if constexpr (Coded) {
      s = StateKernels::slot_of_code(id);
    } else {
      if (id >= A) return false;
      s = slots[id];
    }
    return true;
  }

  // Before a kernel walks a chain: start the loads of every occurrence's weights (or counts) and
  // labels, independent loads the processor overlaps, where the kernel's own loads wait one after
  // another.  CoNLL-2000's 453,000 weights (3.6 MB) and 336,000 attribute slots (2.7 MB) are read
  // at random, beyond the 1 MB L2: without this its loops spent most of their time on cache misses.
  // Two passes: the first starts every occurrence's slot load and branches on nothing; the second
  // reads the slots (by then arriving) and starts the loads they point at — every cache line of a
  // dense row, a sparse attribute's first weights and labels.  With codes there is no slot to
  // fetch, only the second pass.
  template <bool Coded>
  [[gnu::always_inline]] static inline void prefetch(const StateKernels& k, const SequenceView& view,
                                                     const double* sparse, const double* dense) {
    const std::size_t A = k.index_.attribute_count();
    const StateKernels::Slot* slots = k.slots_.data();
    const std::uint64_t count = view.item_begin.back() - view.item_begin.front();
    const std::uint32_t* ids = view.attribute_ids;
    if (A == 0) return;
    if constexpr (!Coded)  // a code is its slot: nothing to fetch first
      for (std::uint64_t i = 0; i < count; ++i) __builtin_prefetch(slots + std::min<std::size_t>(ids[i], A - 1));
    constexpr std::size_t kRowBytes = std::size_t{V} * sizeof(Quad);
    for (std::uint64_t i = 0; i < count; ++i) {
      StateKernels::Slot s;
      if (!slot_at<Coded>(slots, A, ids[i], s)) continue;
      if (s.count == StateKernels::kDense) {
        const char* row = reinterpret_cast<const char*>(dense + std::size_t{s.first} * V * 4);
#pragma GCC unroll 8
        for (std::size_t b = 0; b < kRowBytes; b += 64) __builtin_prefetch(row + b);
        __builtin_prefetch(row + kRowBytes - 1);  // a row need not start on a line
      } else {
        __builtin_prefetch(sparse + s.first);
        if constexpr (V == 0) __builtin_prefetch(k.index_.feature_label.data() + s.first);
        else __builtin_prefetch(k.labels_.data() + s.first);
      }
    }
  }

  template <bool Coded>
  [[gnu::always_inline]] static inline void scores(const StateKernels& k, const double* w, const SequenceView& view,
                                                   double* out) {
    const std::uint32_t L = k.index_.label_count;
    const std::size_t T = view.length();
    const std::size_t A = k.index_.attribute_count();
    const StateKernels::Slot* slots = k.slots_.data();
    const std::uint32_t* begin = k.index_.attribute_begin.data();
    const std::uint8_t* label = k.labels_.data();
    const auto* rows = reinterpret_cast<const MemoryQuad*>(k.dense_weights_.data());
    const auto* masks = reinterpret_cast<const MemoryLanes*>(k.lane_masks_.data());
    const std::uint32_t* ids = view.attribute_ids;
    const double* values = view.values;
    const std::uint64_t origin = view.item_begin.front();
    if (k.prefetch_) prefetch<Coded>(k, view, w, k.dense_weights_.data());
    if constexpr (V == 0) {  // no dense rows: the plain sparse loop itself
      compute_state_scores(k.index_, {w, k.index_.feature_count()}, view, {out, T * L});
    } else {
      alignas(32) double row[4 * V];
      for (std::size_t t = 0; t < T; ++t) {
        Quad acc[V];
#pragma GCC unroll 8
        for (int q = 0; q < V; ++q) acc[q] = Quad{};  // +0.0
        const std::uint64_t i0 = view.item_begin[t] - origin, i1 = view.item_begin[t + 1] - origin;
        for (std::uint64_t i = i0; i < i1; ++i) {
          StateKernels::Slot s;
          if (!slot_at<Coded>(slots, A, ids[i], s)) continue;
          const double v = values ? values[i] : 1.0;
          if (s.count == StateKernels::kDense && (!values || std::isfinite(v))) {
            const MemoryQuad* src = rows + std::size_t{s.first} * V;
            if (!values) {
#pragma GCC unroll 8
              for (int q = 0; q < V; ++q) acc[q] += src[q];
            } else {
#pragma GCC unroll 8
              for (int q = 0; q < V; ++q) acc[q] += src[q] * v;
            }
          } else if (s.count != 0) {
            // Sparse (or dense with a non-finite value): each feature's weight, broadcast and
            // masked to its label's lane, is added to every quad (+0.0 elsewhere: the identity,
            // as above).  The row stays in registers; storing it for a scalar addition and
            // reloading it waited on store forwarding, most of CoNLL-2000's kernel time.
            const bool dense = s.count == StateKernels::kDense;
            const std::uint32_t a = !dense ? 0 : Coded ? k.dense_attribute_[s.first] : ids[i];
            const std::uint32_t p0 = dense ? begin[a] : s.first, p1 = dense ? begin[a + 1] : s.first + s.count;
            for (std::uint32_t p = p0; p < p1; ++p) {
              const double x = values ? w[p] * v : w[p];  // w * 1.0 is w: the same bits
              const Quad broadcast = {x, x, x, x};
              const Lanes bits = reinterpret_cast<Lanes>(broadcast);
              const MemoryLanes* mask = masks + std::size_t{label[p]} * V;
#pragma GCC unroll 8
              for (int q = 0; q < V; ++q) acc[q] += reinterpret_cast<Quad>(bits & mask[q]);
            }
          }
        }
        if (t * L + 4 * V <= T * L) {
          // The whole padded row, its tail over the next item's (written after this one): a
          // copy of fixed size, not a call to memcpy for L doubles on every item.
#pragma GCC unroll 8
          for (int q = 0; q < V; ++q) std::memcpy(out + t * L + 4 * q, &acc[q], sizeof(Quad));
        } else {
#pragma GCC unroll 8
          for (int q = 0; q < V; ++q) std::memcpy(row + 4 * q, &acc[q], sizeof(Quad));
          std::memcpy(out + t * L, row, sizeof(double) * L);
        }
      }
    }
  }

  template <bool Coded>
  [[gnu::always_inline]] static inline void expectations(const StateKernels& k, const SequenceView& view,
                                                         const double* marginals, double* g, double* dense) {
    const std::uint32_t L = k.index_.label_count;
    const std::size_t T = view.length();
    const std::size_t A = k.index_.attribute_count();
    const StateKernels::Slot* slots = k.slots_.data();
    const std::uint32_t* label32 = k.index_.feature_label.data();
    const std::uint8_t* label8 = k.labels_.data();
    const std::uint32_t* ids = view.attribute_ids;
    const double* values = view.values;
    const std::uint64_t origin = view.item_begin.front();
    if (k.prefetch_) prefetch<Coded>(k, view, g, dense);
    constexpr int kLanes = V == 0 ? 1 : 4 * V;
    alignas(32) double padded[kLanes] = {};
    for (std::size_t t = 0; t < T; ++t) {
      const double* p = marginals + t * L;
      Quad pv[V == 0 ? 1 : V];
      if constexpr (V > 0) {
        // Lanes past L: the next item's marginals where there is a next item (they go to
        // dense-row lanes without a feature, which nobody reads), else zeros.
        const double* from = padded;
        if (t * L + 4 * V <= T * L) from = p;
        else std::memcpy(padded, p, sizeof(double) * L);
#pragma GCC unroll 8
        for (int q = 0; q < V; ++q) std::memcpy(&pv[q], from + 4 * q, sizeof(Quad));
      }
      const std::uint64_t i0 = view.item_begin[t] - origin, i1 = view.item_begin[t + 1] - origin;
      for (std::uint64_t i = i0; i < i1; ++i) {
        StateKernels::Slot s;
        if (!slot_at<Coded>(slots, A, ids[i], s)) continue;
        if (s.count == 0) continue;
        const bool is_dense = V > 0 && s.count == StateKernels::kDense;
        const std::uint32_t f0 = s.first, f1 = s.first + s.count;
        if (!values) {  // 1.0 * p is p: the same bits without the product
          if (is_dense) {
            MemoryQuad* dst = reinterpret_cast<MemoryQuad*>(dense) + std::size_t{s.first} * V;
#pragma GCC unroll 8
            for (int q = 0; q < V; ++q) dst[q] += pv[q];
          } else if constexpr (V == 0) {
            for (std::uint32_t f = f0; f < f1; ++f) g[f] += p[label32[f]];
          } else {
            for (std::uint32_t f = f0; f < f1; ++f) g[f] += p[label8[f]];
          }
        } else {
          const double v = values[i];
          if (is_dense) {
            MemoryQuad* dst = reinterpret_cast<MemoryQuad*>(dense) + std::size_t{s.first} * V;
#pragma GCC unroll 8
            for (int q = 0; q < V; ++q) dst[q] += v * pv[q];
          } else if constexpr (V == 0) {
            for (std::uint32_t f = f0; f < f1; ++f) g[f] += v * p[label32[f]];
          } else {
            for (std::uint32_t f = f0; f < f1; ++f) g[f] += v * p[label8[f]];
          }
        }
      }
    }
  }

  template <bool Coded>
  static void scores_default(const StateKernels& k, const double* w, const SequenceView& view, double* out) {
    scores<Coded>(k, w, view, out);
  }
  template <bool Coded>
  static void expectations_default(const StateKernels& k, const SequenceView& view, const double* marginals,
                                   double* g, double* dense) {
    expectations<Coded>(k, view, marginals, g, dense);
  }
#ifdef EXPLICA_CRF_STATE_DISPATCH
  template <bool Coded>
  __attribute__((target("avx2"))) static void scores_avx2(const StateKernels& k, const double* w,
                                                          const SequenceView& view, double* out) {
    scores<Coded>(k, w, view, out);
  }
  template <bool Coded>
  __attribute__((target("avx2"))) static void expectations_avx2(const StateKernels& k, const SequenceView& view,
                                                                const double* marginals, double* g, double* dense) {
    expectations<Coded>(k, view, marginals, g, dense);
  }
#endif

  // The bodies for this machine, reading codes where the kernels take them (k.coded_).
  static void pick(StateKernels& k) {
    if (k.coded_) pick<true>(k);
    else pick<false>(k);
  }
  template <bool Coded>
  static void pick(StateKernels& k) {
    k.scores_ = scores_default<Coded>;
    k.expectations_ = expectations_default<Coded>;
#ifdef EXPLICA_CRF_STATE_DISPATCH
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) {
      k.scores_ = scores_avx2<Coded>;
      k.expectations_ = expectations_avx2<Coded>;
    }
#endif
  }
};

StateKernels::StateKernels(const FeatureIndex& index, std::size_t all_dense_bytes, std::uint32_t features_per_quad,
                           std::size_t prefetch_bytes)
    : index_(index) {
  const std::uint32_t L = index.label_count;
  quads_ = (L + 3) / 4;
  const std::size_t A = index.attribute_count();
  slots_.resize(A);
  std::size_t covered = 0;
  for (std::size_t a = 0; a < A; ++a) covered += index.attribute_begin[a + 1] > index.attribute_begin[a];
  const bool all_dense = covered * quads_ * sizeof(Quad) <= all_dense_bytes;
  for (std::size_t a = 0; a < A; ++a) {
    const std::uint32_t n = index.attribute_begin[a + 1] - index.attribute_begin[a];
    slots_[a] = Slot{index.attribute_begin[a], n};  // sparse (or, n = 0, without features)
    if (n != 0 && quads_ <= kMaxQuads && (all_dense || n >= std::uint64_t{features_per_quad} * quads_)) {
      slots_[a] = Slot{static_cast<std::uint32_t>(dense_rows_++), kDense};
      dense_attribute_.push_back(static_cast<std::uint32_t>(a));
    }
  }
  // The kernels with dense rows read labels from a byte each (L <= 32 there): 453,000 of
  // CoNLL-2000's labels in 0.45 MB instead of 1.8, more of them in the L2 beside the weights.
  if (quads_ <= kMaxQuads) labels_.assign(index.feature_label.begin(), index.feature_label.end());
  dense_weights_.assign(dense_size(), 0.0);
  // Label j's mask: all ones in lane j of a row of quads_ quads, zeros elsewhere.
  lane_masks_.assign(std::size_t{L} * quads_ * 4, 0);
  for (std::uint32_t j = 0; j < L; ++j) lane_masks_[std::size_t{j} * quads_ * 4 + j] = ~std::uint64_t{0};
  // Prefetching pays where the weights do not stay in the caches (CoNLL-2000's 3.6 MB); the rover
  // corpora's 43 kB of weights do.
  prefetch_ = (index.state_count() + dense_size()) * sizeof(double) > prefetch_bytes;
  // Codes where the slot table does not stay in the caches either (the same corpora), and every
  // slot fits a code (first feature below 2^26, at most 31 features to a sparse attribute).
  coded_ = prefetch_ && dense_rows_ > 0 && quads_ <= kMaxQuads && index.state_count() < (std::size_t{1} << 26) &&
           dense_rows_ < (std::size_t{1} << 31);
  for (std::size_t a = 0; coded_ && a < A; ++a) coded_ = slots_[a].count == kDense || slots_[a].count <= kMaxCodeCount;
  switch (dense_rows_ == 0 ? 0 : quads_) {
    case 1: StateKernelBodies<1>::pick(*this); break;
    case 2: StateKernelBodies<2>::pick(*this); break;
    case 3: StateKernelBodies<3>::pick(*this); break;
    case 4: StateKernelBodies<4>::pick(*this); break;
    case 5: StateKernelBodies<5>::pick(*this); break;
    case 6: StateKernelBodies<6>::pick(*this); break;
    case 7: StateKernelBodies<7>::pick(*this); break;
    case 8: StateKernelBodies<8>::pick(*this); break;
    default: StateKernelBodies<0>::pick(*this); break;
  }
}

void StateKernels::set_weights(std::span<const double> w) {
  std::fill(dense_weights_.begin(), dense_weights_.end(), 0.0);
  const std::uint32_t* begin = index_.attribute_begin.data();
  const std::uint32_t* label = index_.feature_label.data();
  for (std::size_t r = 0; r < dense_rows_; ++r) {
    double* row = dense_weights_.data() + r * quads_ * 4;
    const std::uint32_t a = dense_attribute_[r];
    for (std::uint32_t f = begin[a]; f < begin[a + 1]; ++f) row[label[f]] = w[f];
  }
}

void StateKernels::scores(std::span<const double> w, const SequenceView& view, double* out) const {
  scores_(*this, w.data(), view, out);
}

void StateKernels::add_expectations(const SequenceView& view, const double* marginals, double* g, double* dense) const {
  expectations_(*this, view, marginals, g, dense);
}

std::uint32_t StateKernels::code(std::uint32_t attribute) const {
  if (attribute >= slots_.size()) return 0;  // no features: nothing to add
  const Slot s = slots_[attribute];
  if (s.count == kDense) return kDenseCode | s.first;
  return s.count << kCodeCountShift | s.first;
}

void StateKernels::gather(const double* dense, double* g) const {
  const std::uint32_t* begin = index_.attribute_begin.data();
  const std::uint32_t* label = index_.feature_label.data();
  for (std::size_t r = 0; r < dense_rows_; ++r) {
    const double* row = dense + r * quads_ * 4;
    const std::uint32_t a = dense_attribute_[r];
    for (std::uint32_t f = begin[a]; f < begin[a + 1]; ++f) g[f] = row[label[f]];
  }
}

}  // namespace explica::crf
