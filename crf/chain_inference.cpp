#include "crf/chain_inference.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

// The label loops of forward-backward (a[j] += p_i * M[i][j] and the like, L = 22 on CoNLL-2000)
// are compiled twice, for AVX2 (4 doubles a vector) and for the baseline (SSE2, 2), and the
// loader picks one per machine.  Only elementwise products and sums are vectorised (GCC never
// reorders a floating-point sum without -ffast-math, and AVX2 without FMA rounds each operation as
// SSE2 does), so both clones give the same bits.  Not "arch=haswell": that would allow FMA.
// Where AVX-512 runs, forward-backward and the pair sums take vectors of 8 doubles instead
// (forward_backward_avx512 below): AVX-512 brings FMA, so this file is compiled with
// -ffp-contract=off (crf/CMakeLists.txt) and every product is rounded before its sum, as in
// the other versions: the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define EXPLICA_CRF_LABEL_LOOPS __attribute__((target_clones("avx2", "default")))
#define EXPLICA_CRF_WIDE_LABEL_LOOPS 1
#else
#define EXPLICA_CRF_LABEL_LOOPS
#endif

namespace explica::crf {

SequenceView sequence_view(const Dataset& data, std::size_t sequence, std::vector<std::uint32_t>& ids) {
  const auto first = data.sequence_begin[sequence];
  const auto length = data.sequence_begin[sequence + 1] - first;
  data.decode_attributes(sequence, ids);
  return SequenceView{std::span<const std::uint64_t>(data.item_begin).subspan(first, length + 1), ids.data(),
                      data.sequence_value_data(sequence)};
}

TransitionTables make_transition_tables(const FeatureIndex& index, std::span<const double> weights) {
  TransitionTables t;
  update_transition_tables(t, index, weights);
  return t;
}

void update_transition_tables(TransitionTables& t, const FeatureIndex& index, std::span<const double> weights,
                              double scale, bool exponentials) {
  const std::uint32_t L = index.label_count;
  const std::size_t LL = std::size_t{L} * L;
  t.labels = L;
  const double* w = weights.data() + index.transition_offset();
  t.log_transition.resize(LL);
  for (std::size_t k = 0; k < LL; ++k) t.log_transition[k] = scale == 1.0 ? w[k] : w[k] * scale;
  t.log_transition_transposed.resize(LL);
  for (std::uint32_t i = 0; i < L; ++i)
    for (std::uint32_t j = 0; j < L; ++j) t.log_transition_transposed[j * L + i] = t.log_transition[i * L + j];
  const auto exp_of = [](const std::vector<double>& v, std::vector<double>& e) {
    e.resize(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) e[k] = std::exp(v[k]);
  };
  t.padded_stride = (L + 7) / 8 * 8;
  t.log_transition_padded.assign(std::size_t{L} * t.padded_stride, -std::numeric_limits<double>::infinity());
  for (std::uint32_t i = 0; i < L; ++i)
    std::copy_n(t.log_transition.begin() + std::ptrdiff_t{i} * L, L,
                t.log_transition_padded.begin() + std::ptrdiff_t{i} * t.padded_stride);
  const auto scaled = [&](std::size_t offset, std::vector<double>& out) {
    out.resize(L);
    for (std::uint32_t j = 0; j < L; ++j) out[j] = scale == 1.0 ? weights[offset + j] : weights[offset + j] * scale;
  };
  scaled(index.start_offset(), t.log_start);
  scaled(index.end_offset(), t.log_end);
  t.quad_stride = (L + 3) / 4 * 4;
  if (!exponentials) return;
  exp_of(t.log_transition, t.transition);
  exp_of(t.log_transition_transposed, t.transition_transposed);
  t.transition_quads.assign(std::size_t{L} * t.quad_stride, 0.0);
  t.transition_transposed_quads.assign(std::size_t{L} * t.quad_stride, 0.0);
  for (std::uint32_t i = 0; i < L; ++i) {
    std::copy_n(t.transition.begin() + std::ptrdiff_t{i} * L, L,
                t.transition_quads.begin() + std::ptrdiff_t{i} * t.quad_stride);
    std::copy_n(t.transition_transposed.begin() + std::ptrdiff_t{i} * L, L,
                t.transition_transposed_quads.begin() + std::ptrdiff_t{i} * t.quad_stride);
  }
  exp_of(t.log_start, t.start);
  exp_of(t.log_end, t.end);
}

void Workspace::reserve(std::size_t length, std::uint32_t labels) {
  const std::size_t n = length * labels;
  if (scores.size() < n) {
    scores.resize(n);
    exp_scores.resize(n);
    alpha.resize(n);
    beta.resize(n);
    marginals.resize(n);
    next_factor.resize(n);
    backpointers.resize(n);
  }
  if (row_max.size() < length) {
    row_max.resize(length);
    norm.resize(length);
  }
  if (scratch.size() < labels) scratch.resize(labels);
}

void compute_state_scores(const FeatureIndex& index, std::span<const double> weights, const SequenceView& sequence,
                          std::span<double> scores) {
  const std::uint32_t L = index.label_count;
  const std::size_t T = sequence.length();
  std::fill(scores.begin(), scores.begin() + T * L, 0.0);
  const std::uint32_t* begin = index.attribute_begin.data();
  const std::uint32_t* label = index.feature_label.data();
  const double* w = weights.data();
  const std::size_t attributes = index.attribute_count();
  if (T == 0) return;
  const std::uint64_t origin = sequence.item_begin.front();
  for (std::size_t t = 0; t < T; ++t) {
    double* row = scores.data() + t * L;
    for (auto k = sequence.item_begin[t] - origin; k < sequence.item_begin[t + 1] - origin; ++k) {
      const std::uint32_t a = sequence.attribute_ids[k];
      if (a >= attributes) continue;  // an attribute the features do not cover
      const double v = sequence.values ? sequence.values[k] : 1.0;
      for (std::uint32_t p = begin[a]; p < begin[a + 1]; ++p) row[label[p]] += w[p] * v;
    }
  }
}

namespace {

// exp(score - row max) per item; the maxima go to ws.row_max.
void exponentiate_scores(std::size_t T, std::uint32_t L, Workspace& ws) {
  for (std::size_t t = 0; t < T; ++t) {
    const double* s = ws.scores.data() + t * L;
    double* e = ws.exp_scores.data() + t * L;
    const double m = *std::max_element(s, s + L);
    ws.row_max[t] = m;
    for (std::uint32_t j = 0; j < L; ++j) e[j] = std::exp(s[j] - m);
  }
}

// The products over the transition matrix with the row of labels in Q vector registers of four
// doubles (L <= 4Q), for L up to 32.  The loops below kept a[j] in memory, so each of the L
// additions into it waited for the previous one's store to be forwarded (a third of the rover
// corpus's forward-backward time).  Every lane does what the scalar loop did for its label, in
// the same order: out[j] = +0.0, then out[j] += x[k] * M[k][j] (forward; M = transition) or
// M[k][j] * x[k] (backward; M = the transposed table) for k ascending; lanes past L read the
// tables' +0.0 padding and are dropped.  Products and sums only, no FMA in either clone.
// W doubles a vector (4: AVX2, or two SSE2 registers; 8: AVX-512), in registers and in memory at
// any double's address.
template <int W>
struct LaneVectors {
  typedef double Vec __attribute__((vector_size(8 * W)));
  typedef double Memory __attribute__((vector_size(8 * W), aligned(8), may_alias));
};
typedef LaneVectors<4>::Vec Quad;

// V vectors of W labels a row (L <= W * V; the tables' rows padded to quad_stride, which W divides).
template <int W, int V, bool kFactorFirst>
[[gnu::always_inline]] inline void vector_product(const TransitionTables& tables, const double* table, const double* x,
                                                  double* out) {
  using Vec = typename LaneVectors<W>::Vec;
  const std::uint32_t L = tables.labels;
  const std::uint32_t stride = tables.quad_stride / W;  // vectors a table row
  const auto* m = reinterpret_cast<const typename LaneVectors<W>::Memory*>(table);
  Vec acc[V];
#pragma GCC unroll 8
  for (int q = 0; q < V; ++q) acc[q] = Vec{};
  for (std::uint32_t k = 0; k < L; ++k, m += stride) {
    const Vec b = x[k] - Vec{};  // x[k] in every lane (x - +0.0 is x, -0.0 included)
#pragma GCC unroll 8
    for (int q = 0; q < V; ++q) {
      if constexpr (kFactorFirst) acc[q] += b * m[q];
      else acc[q] += m[q] * b;
    }
  }
  alignas(64) double row[W * V];
#pragma GCC unroll 8
  for (int q = 0; q < V; ++q) std::memcpy(row + W * q, &acc[q], sizeof(Vec));
  std::memcpy(out, row, sizeof(double) * L);
}

// out = x * M (forward) or M * x (backward, M transposed), through vector_product when L allows.
template <int W, bool kFactorFirst>
[[gnu::always_inline]] inline bool product_of(const TransitionTables& tables, const std::vector<double>& table,
                                              const double* x, double* out) {
  if (table.empty() || tables.quad_stride % W != 0) return false;  // tables not made by make_transition_tables
  switch (tables.quad_stride / W) {
    case 1: vector_product<W, 1, kFactorFirst>(tables, table.data(), x, out); return true;
    case 2: vector_product<W, 2, kFactorFirst>(tables, table.data(), x, out); return true;
    case 3: vector_product<W, 3, kFactorFirst>(tables, table.data(), x, out); return true;
    case 4: vector_product<W, 4, kFactorFirst>(tables, table.data(), x, out); return true;
    case 5: if constexpr (W == 4) { vector_product<W, 5, kFactorFirst>(tables, table.data(), x, out); return true; } return false;
    case 6: if constexpr (W == 4) { vector_product<W, 6, kFactorFirst>(tables, table.data(), x, out); return true; } return false;
    case 7: if constexpr (W == 4) { vector_product<W, 7, kFactorFirst>(tables, table.data(), x, out); return true; } return false;
    case 8: if constexpr (W == 4) { vector_product<W, 8, kFactorFirst>(tables, table.data(), x, out); return true; } return false;
    default: return false;
  }
}

// Normalised forward vectors into ws.alpha, normalisers into ws.norm; returns log Z.
template <int W>
[[gnu::always_inline]] inline double forward_with(const TransitionTables& tables, std::size_t T, Workspace& ws) {
  const std::uint32_t L = tables.labels;
  double log_z = 0;
  for (std::size_t t = 0; t < T; ++t) {
    double* a = ws.alpha.data() + t * L;
    const double* e = ws.exp_scores.data() + t * L;
    if (t == 0) {
      for (std::uint32_t j = 0; j < L; ++j) a[j] = tables.start[j] * e[j];
    } else {
      const double* prev = a - L;
      if (!product_of<W, true>(tables, tables.transition_quads, prev, a)) {
        std::fill(a, a + L, 0.0);
        for (std::uint32_t i = 0; i < L; ++i) {
          const double pi = prev[i];
          const double* row = tables.transition.data() + std::size_t{i} * L;
          for (std::uint32_t j = 0; j < L; ++j) a[j] += pi * row[j];
        }
      }
      for (std::uint32_t j = 0; j < L; ++j) a[j] *= e[j];
    }
    double sum = 0;
    for (std::uint32_t j = 0; j < L; ++j) sum += a[j];
    const double inv = 1.0 / sum;
    for (std::uint32_t j = 0; j < L; ++j) a[j] *= inv;
    ws.norm[t] = sum;
    log_z += ws.row_max[t] + std::log(sum);
  }
  const double* last = ws.alpha.data() + (T - 1) * L;
  double z_end = 0;
  for (std::uint32_t i = 0; i < L; ++i) z_end += last[i] * tables.end[i];
  ws.scratch[0] = z_end;
  return log_z + std::log(z_end);
}

EXPLICA_CRF_LABEL_LOOPS double forward(const TransitionTables& tables, std::size_t T, Workspace& ws) {
  return forward_with<4>(tables, T, ws);
}

}  // namespace

double log_partition(const TransitionTables& tables, std::size_t length, Workspace& ws) {
  if (length == 0) return 0.0;
  exponentiate_scores(length, tables.labels, ws);
  return forward(tables, length, ws);
}

namespace {

// Rows i0 .. i0 + R - 1 of the pair sums, Q vectors of W a row (L <= W Q), kept in registers for the whole
// chain: the loop below loaded and stored every row at every step (L x L additions a step, each
// through memory).  For each (i, j) the additions are the loop's, in its order (t descending),
// and the products the same ai * tmp[j]; lanes past L compute on whatever follows a row and are
// never stored.
template <int W, int Q, int R>
[[gnu::always_inline]] inline void pair_sum_rows(std::uint32_t L, std::size_t T, const double* alpha,
                                                 const double* next_factor, double* sums, std::uint32_t i0) {
  using Vec = typename LaneVectors<W>::Vec;
  Vec acc[R][Q];
  alignas(64) double buffer[W * Q] = {};
#pragma GCC unroll 4
  for (int r = 0; r < R; ++r) {
    std::memcpy(buffer, sums + std::size_t{i0 + r} * L, sizeof(double) * L);
#pragma GCC unroll 8
    for (int q = 0; q < Q; ++q) std::memcpy(&acc[r][q], buffer + W * q, sizeof(Vec));
  }
  alignas(64) double padded[W * Q] = {};
  // Rows 0 .. T-2 of next_factor exist (the caller's storage may end there): a step's quads
  // are read in place when they end inside them, else from a padded copy.
  const std::size_t rows_end = (T - 1) * L;
  for (std::size_t t = T - 1; t-- > 0;) {
    const double* tmp = next_factor + t * L;
    if (t * L + W * Q > rows_end) {
      std::memcpy(padded, tmp, sizeof(double) * L);
      tmp = padded;
    }
    Vec m[Q];
#pragma GCC unroll 8
    for (int q = 0; q < Q; ++q) std::memcpy(&m[q], tmp + W * q, sizeof(Vec));
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) {
      const Vec b = alpha[t * L + i0 + r] - Vec{};  // in every lane
#pragma GCC unroll 8
      for (int q = 0; q < Q; ++q) acc[r][q] += b * m[q];
    }
  }
#pragma GCC unroll 4
  for (int r = 0; r < R; ++r) {
#pragma GCC unroll 8
    for (int q = 0; q < Q; ++q) std::memcpy(buffer + W * q, &acc[r][q], sizeof(Vec));
    std::memcpy(sums + std::size_t{i0 + r} * L, buffer, sizeof(double) * L);
  }
}

// All rows, R at a time (as many as the vector registers hold beside a step's vectors: 16 of
// AVX2's, 32 of AVX-512's).
template <int W, int Q>
[[gnu::always_inline]] inline void pair_sums_in_registers(std::uint32_t L, std::size_t T, const double* alpha,
                                                          const double* next_factor, double* sums) {
  constexpr int R = W == 8 ? (Q <= 3 ? 8 : 6) : Q <= 2 ? 4 : Q <= 4 ? 3 : Q <= 6 ? 2 : 1;
  std::uint32_t i = 0;
  for (; i + R <= L; i += R) pair_sum_rows<W, Q, R>(L, T, alpha, next_factor, sums, i);
  for (; i < L; ++i) pair_sum_rows<W, Q, 1>(L, T, alpha, next_factor, sums, i);
}

void plain_pair_sums(std::uint32_t L, std::size_t T, const double* alpha, const double* next_factor, double* sums) {
  // t descending, as the backward pass met them (the order of the additions is the bits).
  for (std::size_t t = T - 1; t-- > 0;) {
    const double* a = alpha + t * L;
    const double* tmp = next_factor + t * L;
    for (std::uint32_t i = 0; i < L; ++i) {
      const double ai = a[i];
      double* row = sums + std::size_t{i} * L;
      for (std::uint32_t j = 0; j < L; ++j) row[j] += ai * tmp[j];
    }
  }
}

// add_pair_marginal_sums' contract with vectors of W labels, or the plain loop where L is past
// their reach.
template <int W>
[[gnu::always_inline]] inline void pair_sums_with(std::uint32_t L, std::size_t T, const double* alpha,
                                                  const double* next_factor, double* sums) {
  if (T < 2) return;
  switch ((L + W - 1) / W) {
    case 1: return pair_sums_in_registers<W, 1>(L, T, alpha, next_factor, sums);
    case 2: return pair_sums_in_registers<W, 2>(L, T, alpha, next_factor, sums);
    case 3: return pair_sums_in_registers<W, 3>(L, T, alpha, next_factor, sums);
    case 4: return pair_sums_in_registers<W, 4>(L, T, alpha, next_factor, sums);
    case 5: if constexpr (W == 4) return pair_sums_in_registers<W, 5>(L, T, alpha, next_factor, sums); break;
    case 6: if constexpr (W == 4) return pair_sums_in_registers<W, 6>(L, T, alpha, next_factor, sums); break;
    case 7: if constexpr (W == 4) return pair_sums_in_registers<W, 7>(L, T, alpha, next_factor, sums); break;
    case 8: if constexpr (W == 4) return pair_sums_in_registers<W, 8>(L, T, alpha, next_factor, sums); break;
    default: break;
  }
  plain_pair_sums(L, T, alpha, next_factor, sums);
}

// Forward-backward (the public forward_backward's contract), with vectors of W labels.
template <int W>
[[gnu::always_inline]] inline double forward_backward_with(const TransitionTables& tables, std::size_t T,
                                                           Workspace& ws, std::span<double> pair_sums) {
  if (T == 0) return 0.0;
  const std::uint32_t L = tables.labels;
  exponentiate_scores(T, L, ws);
  const double log_z = forward_with<W>(tables, T, ws);
  const double z_end = ws.scratch[0];
  double* last_beta = ws.beta.data() + (T - 1) * L;
  for (std::uint32_t i = 0; i < L; ++i) last_beta[i] = tables.end[i] / z_end;
  for (std::size_t t = T - 1; t-- > 0;) {
    const double* next_beta = ws.beta.data() + (t + 1) * L;
    const double* e = ws.exp_scores.data() + (t + 1) * L;
    const double inv = 1.0 / ws.norm[t + 1];
    double* tmp = ws.next_factor.data() + t * L;
    for (std::uint32_t j = 0; j < L; ++j) tmp[j] = e[j] * next_beta[j] * inv;
    double* b = ws.beta.data() + t * L;
    if (product_of<W, false>(tables, tables.transition_transposed_quads, tmp, b)) continue;
    std::fill(b, b + L, 0.0);
    for (std::uint32_t j = 0; j < L; ++j) {
      const double tj = tmp[j];
      const double* column = tables.transition_transposed.data() + std::size_t{j} * L;
      for (std::uint32_t i = 0; i < L; ++i) b[i] += column[i] * tj;
    }
  }
  if (!pair_sums.empty()) pair_sums_with<W>(L, T, ws.alpha.data(), ws.next_factor.data(), pair_sums.data());
  const std::size_t n = T * L;
  for (std::size_t k = 0; k < n; ++k) ws.marginals[k] = ws.alpha[k] * ws.beta[k];
  return log_z;
}

#ifdef EXPLICA_CRF_WIDE_LABEL_LOOPS
__attribute__((target("avx512f"))) double forward_backward_avx512(const TransitionTables& tables, std::size_t T,
                                                                  Workspace& ws, std::span<double> pair_sums) {
  return forward_backward_with<8>(tables, T, ws, pair_sums);
}
__attribute__((target("avx512f"))) void pair_sums_avx512(std::uint32_t L, std::size_t T, const double* alpha,
                                                         const double* next_factor, double* sums) {
  pair_sums_with<8>(L, T, alpha, next_factor, sums);
}
// AVX-512 here, and the tables' rows a whole number of its vectors (L = 5-8, 13-16, 21-24, 29-32).
bool wide_vectors() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") != 0;
  }();
  return has;
}
#endif

}  // namespace

EXPLICA_CRF_LABEL_LOOPS double forward_backward(const TransitionTables& tables, std::size_t T, Workspace& ws,
                                                std::span<double> pair_sums) {
#ifdef EXPLICA_CRF_WIDE_LABEL_LOOPS
  if (wide_vectors() && tables.quad_stride % 8 == 0) return forward_backward_avx512(tables, T, ws, pair_sums);
#endif
  return forward_backward_with<4>(tables, T, ws, pair_sums);
}

std::vector<ForwardBackwardFunction> forward_backward_versions() {
  std::vector<ForwardBackwardFunction> versions{
      [](const TransitionTables& tables, std::size_t T, Workspace& ws, std::span<double> pair_sums) {
        return forward_backward_with<4>(tables, T, ws, pair_sums);
      }};
#ifdef EXPLICA_CRF_WIDE_LABEL_LOOPS
  if (wide_vectors()) versions.push_back(forward_backward_avx512);
#endif
  return versions;
}

EXPLICA_CRF_LABEL_LOOPS void add_pair_marginal_sums(std::uint32_t L, std::size_t T, const double* alpha,
                                                    const double* next_factor, std::span<double> pair_sums) {
#ifdef EXPLICA_CRF_WIDE_LABEL_LOOPS
  if (wide_vectors()) return pair_sums_avx512(L, T, alpha, next_factor, pair_sums.data());
#endif
  pair_sums_with<4>(L, T, alpha, next_factor, pair_sums.data());
}

void viterbi_first(const TransitionTables& tables, const double* scores_row, double* first) {
  for (std::uint32_t j = 0; j < tables.labels; ++j) first[j] = tables.log_start[j] + scores_row[j];
}

namespace {

// W labels' running maxima a vector (GCC vector extensions, W = 4: one AVX2 register or two SSE2
// ones; W = 8: one AVX-512 register).  Each lane does what the scalar scan does.
template <int W>
struct ViterbiVectors {
  typedef double Doubles __attribute__((vector_size(8 * W)));
  typedef long long Labels __attribute__((vector_size(8 * W)));
  // W doubles at any address of a double, read in place (may_alias: they are doubles).  No helper
  // returns one: a vector in a signature has no register to travel in in the default build.
  typedef double UnalignedDoubles __attribute__((vector_size(8 * W), aligned(8), may_alias));
};

// Labels j .. j + W*V - 1 of a Viterbi step (those past L are computed on the table's padding
// and dropped): V independent dependency chains of W labels, so that they overlap.
template <int W, int V>
[[gnu::always_inline]] inline void viterbi_labels(const TransitionTables& tables, std::uint32_t j,
                                                  const double* previous, const double* scores_row, double* next,
                                                  std::uint32_t* back) {
  using Doubles = typename ViterbiVectors<W>::Doubles;
  using Labels = typename ViterbiVectors<W>::Labels;
  using UnalignedDoubles = typename ViterbiVectors<W>::UnalignedDoubles;
  const std::uint32_t L = tables.labels;
  const std::size_t stride = tables.padded_stride;
  const auto* row = reinterpret_cast<const UnalignedDoubles*>(tables.log_transition_padded.data() + j);
  Doubles best[V];
  Labels label[V];
#pragma GCC unroll 4
  for (int v = 0; v < V; ++v) {
    best[v] = previous[0] + row[v];
    label[v] = Labels{};
  }
  for (std::uint32_t i = 1; i < L; ++i) {
    row = reinterpret_cast<const UnalignedDoubles*>(tables.log_transition_padded.data() + i * stride + j);
    const double p = previous[i];
    const Labels index = Labels{} + static_cast<long long>(i);
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) {
      const Doubles c = p + row[v];
      const Labels better = c > best[v];
      best[v] = better ? c : best[v];
      label[v] = better ? index : label[v];
    }
  }
#pragma GCC unroll 4
  for (int v = 0; v < V; ++v)
#pragma GCC unroll 8
    for (std::uint32_t k = 0; k < static_cast<std::uint32_t>(W); ++k) {
      const std::uint32_t at = j + static_cast<std::uint32_t>(W * v) + k;
      if (at >= L) break;
      next[at] = best[v][k] + scores_row[at];
      back[at] = static_cast<std::uint32_t>(label[v][k]);
    }
}

// All labels, W*V a pass (as many chains as the registers hold), then the rest.
template <int W, int V>
[[gnu::always_inline]] inline void viterbi_step_with(const TransitionTables& tables, const double* previous,
                                                     const double* scores_row, double* next, std::uint32_t* back) {
  constexpr std::uint32_t kPass = W * V;
  const std::uint32_t L = tables.labels;
  std::uint32_t j = 0;
  for (; L - j > kPass; j += kPass) viterbi_labels<W, V>(tables, j, previous, scores_row, next, back);
  switch ((L - j + W - 1) / W) {  // 0 to V vectors left
    case 4: if constexpr (V >= 4) viterbi_labels<W, 4>(tables, j, previous, scores_row, next, back); break;
    case 3: if constexpr (V >= 3) viterbi_labels<W, 3>(tables, j, previous, scores_row, next, back); break;
    case 2: if constexpr (V >= 2) viterbi_labels<W, 2>(tables, j, previous, scores_row, next, back); break;
    case 1: viterbi_labels<W, 1>(tables, j, previous, scores_row, next, back); break;
    default: break;
  }
}

void viterbi_step_default(const TransitionTables& tables, const double* previous, const double* scores_row,
                          double* next, std::uint32_t* back) {
  viterbi_step_with<4, 2>(tables, previous, scores_row, next, back);  // 16 SSE2 registers: two chains
}

// The Viterbi step has additions and comparisons only (nothing to contract into an FMA), so
// AVX-512 may serve too: every version gives the same bits.  Chosen once, by the loader (ifunc).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define EXPLICA_CRF_VITERBI_DISPATCH 1
#include <immintrin.h>
__attribute__((target("avx2"))) void viterbi_step_avx2(const TransitionTables& tables, const double* previous,
                                                       const double* scores_row, double* next, std::uint32_t* back) {
  viterbi_step_with<4, 4>(tables, previous, scores_row, next, back);
}

// Up to sixteen labels (FF-EXPD's models have 14) in two registers of eight, written with
// AVX-512's masks: the labels of all sixteen lanes in one register of 32-bit lanes, and the
// results added to the state scores and stored through masks, where the generic version
// extracted, added and stored the sixteen lanes one by one (a third of its step at L = 14).
// The same operations as viterbi_labels: each candidate one addition previous[i] +
// log_transition[i][j]; `c > best ? c : best` compiles to
// MAXPD (which returns its second operand unless the first is greater, NaN and equal zeros included), and a label is replaced when the
// candidate is strictly greater (an ordered comparison: never by a NaN).
template <bool kTwoVectors>
__attribute__((target("avx512f"))) inline void viterbi_step_avx512_16(const TransitionTables& tables,
                                                                     const double* previous,
                                                                     const double* scores_row, double* next,
                                                                     std::uint32_t* back) {
  const std::uint32_t L = tables.labels;
  const std::size_t stride = tables.padded_stride;
  const double* row = tables.log_transition_padded.data();
  __m512d p = _mm512_set1_pd(previous[0]);
  __m512d best0 = _mm512_add_pd(p, _mm512_loadu_pd(row));
  __m512d best1 = kTwoVectors ? _mm512_add_pd(p, _mm512_loadu_pd(row + 8)) : _mm512_setzero_pd();
  __m512i labels = _mm512_setzero_si512();
  for (std::uint32_t i = 1; i < L; ++i) {
    row += stride;
    p = _mm512_set1_pd(previous[i]);
    const __m512d c0 = _mm512_add_pd(p, _mm512_loadu_pd(row));
    __mmask16 better = _mm512_cmp_pd_mask(c0, best0, _CMP_GT_OQ);
    best0 = c0 > best0 ? c0 : best0;  // MAXPD (GCC 12's _mm512_max_pd warns of its own undefined operand)
    if constexpr (kTwoVectors) {
      const __m512d c1 = _mm512_add_pd(p, _mm512_loadu_pd(row + 8));
      better = _mm512_kunpackb(_mm512_cmp_pd_mask(c1, best1, _CMP_GT_OQ), better);
      best1 = c1 > best1 ? c1 : best1;
    }
    labels = _mm512_mask_set1_epi32(labels, better, static_cast<int>(i));
  }
  const __mmask8 low = L >= 8 ? __mmask8(0xff) : __mmask8((1u << L) - 1);
  _mm512_mask_storeu_pd(next, low, _mm512_add_pd(best0, _mm512_maskz_loadu_pd(low, scores_row)));
  if constexpr (kTwoVectors) {
    const __mmask8 high = __mmask8((1u << (L - 8)) - 1);
    _mm512_mask_storeu_pd(next + 8, high, _mm512_add_pd(best1, _mm512_maskz_loadu_pd(high, scores_row + 8)));
  }
  _mm512_mask_storeu_epi32(back, __mmask16((1u << L) - 1), labels);
}

__attribute__((target("avx512f"))) void viterbi_step_avx512(const TransitionTables& tables, const double* previous,
                                                            const double* scores_row, double* next,
                                                            std::uint32_t* back) {
  if (tables.labels <= 8) viterbi_step_avx512_16<false>(tables, previous, scores_row, next, back);
  else if (tables.labels <= 16) viterbi_step_avx512_16<true>(tables, previous, scores_row, next, back);
  else viterbi_step_with<8, 2>(tables, previous, scores_row, next, back);
}
#endif

}  // namespace

std::vector<ViterbiStepFunction> viterbi_step_versions() {
  std::vector<ViterbiStepFunction> versions{viterbi_step_default};
#ifdef EXPLICA_CRF_VITERBI_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) versions.push_back(viterbi_step_avx2);
  if (__builtin_cpu_supports("avx512f")) versions.push_back(viterbi_step_avx512);
#endif
  return versions;
}

#ifdef EXPLICA_CRF_VITERBI_DISPATCH
extern "C" {
static ViterbiStepFunction explica_crf_resolve_viterbi_step() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return viterbi_step_avx512;
  if (__builtin_cpu_supports("avx2")) return viterbi_step_avx2;
  return viterbi_step_default;
}
}
#endif

// next[j] = scores_row[j] + max_i (previous[i] + log_transition[i][j]), back[j] = the smallest
// maximising i: for each i in ascending order, a candidate replaces the running maximum only when
// strictly greater, which keeps the smallest i on ties and never takes a NaN, exactly as the
// scalar scan this replaced.  Branch-free (the comparisons are data dependent; mispredicting them
// cost more than the additions), a vector of labels j at a time, up to sixteen labels a pass so
// that the dependency chains overlap; every candidate is the same single addition previous[i] +
// log_transition[i][j], so the sums, maxima and ties are the scalar code's bit for bit (checked
// against a plain scan in tests/crf/chain_inference_test.cpp, every version).  FF-EXPD runs it
// |relaxed suffix| times an evaluation at L = 14: it was half of the evaluation's CRF part with the
// two-column scalar loop (tests/bench/README.md, "FF-EXPD").
#ifdef EXPLICA_CRF_VITERBI_DISPATCH
void viterbi_step(const TransitionTables& tables, const double* previous, const double* scores_row, double* next,
                  std::uint32_t* back) __attribute__((ifunc("explica_crf_resolve_viterbi_step")));
#else
void viterbi_step(const TransitionTables& tables, const double* previous, const double* scores_row, double* next,
                  std::uint32_t* back) {
  viterbi_step_default(tables, previous, scores_row, next, back);
}
#endif

std::pair<std::uint32_t, double> viterbi_final(const TransitionTables& tables, const double* last) {
  std::uint32_t best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < tables.labels; ++i) {
    const double v = last[i] + tables.log_end[i];
    if (v > best_score) {
      best_score = v;
      best = i;
    }
  }
  return {best, best_score};
}

double viterbi(const TransitionTables& tables, std::size_t T, Workspace& ws, std::span<std::uint32_t> labels) {
  if (T == 0) return 0.0;
  const std::uint32_t L = tables.labels;
  double* delta = ws.alpha.data();  // alpha's memory is free during decoding
  viterbi_first(tables, ws.scores.data(), delta);
  for (std::size_t t = 1; t < T; ++t)
    viterbi_step(tables, delta + (t - 1) * L, ws.scores.data() + t * L, delta + t * L,
                 ws.backpointers.data() + t * L);
  auto [y, score] = viterbi_final(tables, delta + (T - 1) * L);
  labels[T - 1] = y;
  for (std::size_t t = T - 1; t > 0; --t) {
    y = ws.backpointers[t * L + y];
    labels[t - 1] = y;
  }
  return score;
}

}  // namespace explica::crf
