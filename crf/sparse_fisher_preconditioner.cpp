#include "crf/sparse_fisher_preconditioner.hpp"

// Why G has no cross-attribute blocks.  The Fisher matrix of a linear-chain CRF couples two state
// features whenever their attributes occur in the same item (and, through the chain, in nearby
// items).  Keeping the same-item couplings makes G's pattern that of A A', A the feature x item
// incidence.  On CoNLL-2000 (CRFsuite's feature set, 453,138 weights, 19 attributes an item,
// nnz(A) = 30.6 M) cholmod_analyze predicts nnz(L) = 6.3e9 (75 GB) and 4.5e14 flops per
// factorization (analyze_cross_attribute_fill_in; crf_bench --fill-in-study 1): unbounded.  The
// block diagonal by attribute has no fill-in at all: nnz(L) = nnz(G) = 742,992 there, assembled in
// 0.35 CPU s and factored in 0.09 CPU s, so it is what G is.  The transition block is dense (at most
// kMaxDenseTransitions^2/2 entries: 145 enabled transitions on CoNLL-2000), START and END are
// dense L x L blocks.
//
// Why G is damped (M = 2 c2 I + 0.01 G rather than 2 c2 I + G).  A block diagonal drops exactly
// the couplings that make CRF features redundant: two attributes that always occur together
// (w[0]=the and pos[0]=DT; in plan corpora, state facts true in every step) give H the nearly
// singular pair N c [[1,1],[1,1]] + 2 c2 I, which block-diagonal scaling turns from "one large
// eigenvalue among many at 2 c2", easy for CG, into a spread of tiny ones.  Measured (CG
// iterations to convergence): CoNLL-2000, first 2000 sentences: none 229, G 306, 0.01 G 206;
// fig3 plan corpus: none 624, G 1433, 0.01 G 977.  LIBLINEAR damps its diagonal preconditioner
// with the same weight for the same reason (Hsia, Chiang & Lin 2018).  Bounded variants that keep
// some cross-attribute couplings (same-label blocks over each label's 256 most frequent
// features, undamped) did no better (289 and 646 iterations) and cost a 0.5-0.8 s assembly.
// On these corpora even the damped G does not beat plain CG everywhere (see crf/README.md);
// `preconditioner=none` turns it off.

#include <suitesparse/cholmod.h>

#include <algorithm>
#include <ctime>
#include <stdexcept>
#include <string>

namespace explica::crf {
namespace {

double cpu_now() { return double(std::clock()) / CLOCKS_PER_SEC; }

// One cholmod_common, started on construction and finished on destruction (after every object
// it allocated has been freed by its owner).
struct CholmodCommon {
  cholmod_common common{};
  CholmodCommon() {
    cholmod_start(&common);
    common.print = 0;  // errors are reported by exceptions, not on stderr
  }
  ~CholmodCommon() { cholmod_finish(&common); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &common; }
};

// Owning handles for CHOLMOD objects; they must die before their common.
template <class T, int (*Free)(T**, cholmod_common*)>
class CholmodHandle {
 public:
  explicit CholmodHandle(cholmod_common* common) : common_(common) {}
  ~CholmodHandle() { reset(); }
  CholmodHandle(const CholmodHandle&) = delete;
  CholmodHandle& operator=(const CholmodHandle&) = delete;
  void reset(T* value = nullptr) {
    if (value_) Free(&value_, common_);
    value_ = value;
  }
  T* get() const { return value_; }
  T** out() { return &value_; }  // for cholmod_solve2's allocate-if-needed handles
  T* operator->() const { return value_; }

 private:
  cholmod_common* common_;
  T* value_ = nullptr;
};

using Sparse = CholmodHandle<cholmod_sparse, cholmod_free_sparse>;
using Factor = CholmodHandle<cholmod_factor, cholmod_free_factor>;
using Dense = CholmodHandle<cholmod_dense, cholmod_free_dense>;

[[noreturn]] void fail(const char* what, const cholmod_common& c) {
  throw std::runtime_error(std::string("CHOLMOD ") + what + " failed (status " + std::to_string(c.status) + ")");
}

}  // namespace

struct SparseFisherPreconditioner::Cholmod {
  CholmodCommon common;  // declared first: destroyed last
  Sparse matrix{common.get()};
  Factor factor{common.get()};
  Dense rhs{common.get()}, solution{common.get()}, y_work{common.get()}, e_work{common.get()},
      product{common.get()};
  double extra_ridge = 0;  // added to the diagonal when CHOLMOD finds M not positive definite
};

SparseFisherPreconditioner::SparseFisherPreconditioner(const ChainHessian& hessian)
    : hessian_(hessian), cholmod_(std::make_unique<Cholmod>()) {
  const double start_cpu = cpu_now();
  const FeatureIndex& index = hessian_.index();
  const std::uint32_t L = index.label_count;
  const std::size_t F = index.feature_count(), S = index.state_count();
  disabled_.assign(F, 0);
  const auto& disabled = disabled_;
  for (const auto f : hessian_.disabled()) disabled_[f] = 1;
  transition_position_.assign(std::size_t{L} * L, -1);
  for (std::size_t k = 0; k < std::size_t{L} * L; ++k)
    if (!disabled[S + k]) {
      transition_position_[k] = static_cast<std::int32_t>(enabled_transitions_.size());
      enabled_transitions_.push_back(static_cast<std::int32_t>(k));
    }
  const bool dense_transitions = enabled_transitions_.size() <= kMaxDenseTransitions;
  for (std::uint32_t j = 0; j < L; ++j) {
    if (!disabled[index.start_offset() + j]) enabled_start_.push_back(static_cast<std::int32_t>(j));
    if (!disabled[index.end_offset() + j]) enabled_end_.push_back(static_cast<std::int32_t>(j));
  }
  // Column q of the lower triangle holds rows q.. of its own block.
  std::vector<std::size_t> count(F, 1);
  for (std::size_t a = 0; a < index.attribute_count(); ++a)
    for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
      count[p] = index.attribute_begin[a + 1] - p;
  const std::size_t transitions = enabled_transitions_.size();
  if (dense_transitions)
    for (std::size_t l = 0; l < transitions; ++l) count[S + std::size_t(enabled_transitions_[l])] = transitions - l;
  for (std::size_t l = 0; l < enabled_start_.size(); ++l)
    count[index.start_offset() + std::size_t(enabled_start_[l])] = enabled_start_.size() - l;
  for (std::size_t l = 0; l < enabled_end_.size(); ++l)
    count[index.end_offset() + std::size_t(enabled_end_[l])] = enabled_end_.size() - l;
  std::size_t nonzeros = 0;
  for (const auto c : count) nonzeros += c;
  if (nonzeros > std::size_t{0x7fffffff}) throw std::runtime_error("Fisher preconditioner: too many non-zeros");

  cholmod_common* c = cholmod_->common.get();
  c->supernodal = CHOLMOD_SIMPLICIAL;  // LDL', no BLAS: deterministic, and the blocks are small
  c->final_ll = 0;
  c->nmethods = 1;
  c->method[0].ordering = CHOLMOD_AMD;
  c->postorder = 1;
  cholmod_->matrix.reset(cholmod_allocate_sparse(F, F, nonzeros, 1, 1, -1, CHOLMOD_REAL, c));
  if (!cholmod_->matrix.get()) fail("allocate_sparse", *c);
  auto* column = static_cast<std::int32_t*>(cholmod_->matrix->p);
  auto* rows = static_cast<std::int32_t*>(cholmod_->matrix->i);
  column[0] = 0;
  for (std::size_t q = 0; q < F; ++q) column[q + 1] = column[q] + static_cast<std::int32_t>(count[q]);
  auto fill_block = [&](std::size_t offset, const std::vector<std::int32_t>& block) {
    for (std::size_t l = 0; l < block.size(); ++l) {
      std::int32_t* r = rows + column[offset + std::size_t(block[l])];
      for (std::size_t m = l; m < block.size(); ++m) *r++ = static_cast<std::int32_t>(offset) + block[m];
    }
  };
  for (std::size_t q = 0; q < F; ++q) rows[column[q]] = static_cast<std::int32_t>(q);  // diagonals
  for (std::size_t a = 0; a < index.attribute_count(); ++a)
    for (auto q = index.attribute_begin[a]; q < index.attribute_begin[a + 1]; ++q)
      for (auto p = q; p < index.attribute_begin[a + 1]; ++p) rows[column[q] + (p - q)] = static_cast<std::int32_t>(p);
  if (dense_transitions) fill_block(S, enabled_transitions_);
  fill_block(index.start_offset(), enabled_start_);
  fill_block(index.end_offset(), enabled_end_);
  std::fill_n(static_cast<double*>(cholmod_->matrix->x), nonzeros, 0.0);

  cholmod_->factor.reset(cholmod_analyze(cholmod_->matrix.get(), c));
  if (!cholmod_->factor.get()) fail("analyze", *c);
  cholmod_->rhs.reset(cholmod_allocate_dense(F, 1, F, CHOLMOD_REAL, c));
  cholmod_->product.reset(cholmod_allocate_dense(F, 1, F, CHOLMOD_REAL, c));
  if (!cholmod_->rhs.get() || !cholmod_->product.get()) fail("allocate_dense", *c);

  mu_.resize(2 * std::size_t{L});

  xi_.resize(transitions);
  kept_.reserve(transitions);
  statistics_.dimension = F;
  statistics_.matrix_nonzeros = nonzeros;
  statistics_.factor_nonzeros = c->lnz;
  statistics_.transition_block = dense_transitions ? transitions : 0;
  statistics_.analyze_seconds = cpu_now() - start_cpu;
}

SparseFisherPreconditioner::~SparseFisherPreconditioner() = default;

void SparseFisherPreconditioner::assemble() {
  const FeatureIndex& index = hessian_.index();
  const Dataset& data = hessian_.data();
  const std::uint32_t L = index.label_count;
  const std::size_t F = index.feature_count(), S = index.state_count();
  const auto* column = static_cast<const std::int32_t*>(cholmod_->matrix->p);
  auto* x = static_cast<double*>(cholmod_->matrix->x);
  std::fill_n(x, static_cast<std::size_t>(column[F]), 0.0);
  const std::uint32_t* begin = index.attribute_begin.data();
  const std::uint32_t* label = index.feature_label.data();
  const double* transition = hessian_.tables().transition.data();
  const bool dense_transitions = statistics_.transition_block > 0;
  double* mu = mu_.data();
  double* next = mu_.data() + L;
  // Covariance of the indicators of `members` (labels) under the distribution p, into the dense
  // lower block whose columns start at `offset`.
  auto add_label_block = [&](std::size_t offset, const std::vector<std::int32_t>& members, const double* p) {
    for (std::size_t l = 0; l < members.size(); ++l) {
      double* col = x + column[offset + std::size_t(members[l])];
      const double pl = p[members[l]];
      col[0] += pl * (1.0 - pl);
      for (std::size_t m = l + 1; m < members.size(); ++m) col[m - l] -= pl * p[members[m]];
    }
  };
  const auto& sequences = hessian_.sequences();
  std::vector<std::uint32_t> ids;
  for (std::size_t n = 0; n < sequences.size(); ++n) {
    const SequenceView view = sequence_view(data, sequences[n], ids);
    const std::size_t T = view.length();
    for (std::size_t t = 0; t < T; ++t) {
      const double* a = hessian_.forward(n, t);
      const double* b = hessian_.backward(n, t);
      for (std::uint32_t j = 0; j < L; ++j) mu[j] = a[j] * b[j];
      for (auto k = view.item_begin[t] - view.item_begin[0]; k < view.item_begin[t + 1] - view.item_begin[0]; ++k) {
        const std::uint32_t attribute = view.attribute_ids[k];
        const double v = view.values ? view.values[k] : 1.0;
        const double v2 = v * v;
        const std::uint32_t last = begin[attribute + 1];
        for (std::uint32_t q = begin[attribute]; q < last; ++q) {
          double* col = x + column[q];
          const double mq = mu[label[q]];
          col[0] += v2 * mq * (1.0 - mq);
          const double scaled = v2 * mq;
          for (std::uint32_t p = q + 1; p < last; ++p) col[p - q] -= scaled * mu[label[p]];
        }
      }
      if (t == 0) add_label_block(index.start_offset(), enabled_start_, mu);
      if (t + 1 == T) add_label_block(index.end_offset(), enabled_end_, mu);
      if (t + 1 == T) continue;
      const double* g_next = hessian_.potential(n, t + 1);
      const double* b_next = hessian_.backward(n, t + 1);
      for (std::uint32_t j = 0; j < L; ++j) next[j] = g_next[j] * b_next[j];
      kept_.clear();
      for (std::size_t l = 0; l < enabled_transitions_.size(); ++l) {
        const auto k = static_cast<std::size_t>(enabled_transitions_[l]);
        const double xi = a[k / L] * transition[k] * next[k % L];
        xi_[l] = xi;
        double& diagonal = x[column[S + k]];
        if (!dense_transitions) {
          diagonal += xi * (1.0 - xi);
          continue;
        }
        diagonal += xi;
        if (xi >= kPairThreshold) kept_.push_back(static_cast<std::int32_t>(l));
      }
      for (std::size_t u = 0; u < kept_.size(); ++u) {
        const auto lu = static_cast<std::size_t>(kept_[u]);
        double* col = x + column[S + std::size_t(enabled_transitions_[lu])];
        for (std::size_t w = u; w < kept_.size(); ++w) {
          const auto lw = static_cast<std::size_t>(kept_[w]);
          col[lw - lu] -= xi_[lu] * xi_[lw];
        }
      }
    }
  }
  // M = 2 c2 I + kFisherWeight * (local Fisher); disabled features: 1 on the diagonal only.
  const double ridge = 2.0 * hessian_.c2() + cholmod_->extra_ridge;
  for (std::int32_t k = 0; k < column[F]; ++k) x[k] *= kFisherWeight;
  for (std::size_t f = 0; f < F; ++f) {
    double& diagonal = x[column[f]];
    diagonal = disabled_[f] ? 1.0 : diagonal + ridge;
  }
}

void SparseFisherPreconditioner::factorize() {
  cholmod_common* c = cholmod_->common.get();
  for (int attempt = 0;; ++attempt) {
    double t0 = cpu_now();
    assemble();
    statistics_.assemble_seconds += cpu_now() - t0;
    t0 = cpu_now();
    const int ok = cholmod_factorize(cholmod_->matrix.get(), cholmod_->factor.get(), c);
    statistics_.factorize_seconds += cpu_now() - t0;
    if (!ok) fail("factorize", *c);
    if (c->status == CHOLMOD_OK) break;
    // Only with c2 = 0 can M be (numerically) singular: add a growing ridge and refactor.
    if (c->status != CHOLMOD_NOT_POSDEF || attempt == 8) fail("factorize", *c);
    cholmod_->extra_ridge = cholmod_->extra_ridge == 0 ? 1e-8 : 100 * cholmod_->extra_ridge;
  }
  ++statistics_.factorizations;
}

void SparseFisherPreconditioner::solve(std::span<const double> r, std::span<double> z) {
  cholmod_common* c = cholmod_->common.get();
  std::copy(r.begin(), r.end(), static_cast<double*>(cholmod_->rhs->x));
  if (!cholmod_solve2(CHOLMOD_A, cholmod_->factor.get(), cholmod_->rhs.get(), nullptr, cholmod_->solution.out(),
                      nullptr, cholmod_->y_work.out(), cholmod_->e_work.out(), c))
    fail("solve2", *c);
  const auto* solution = static_cast<const double*>(cholmod_->solution->x);
  std::copy_n(solution, z.size(), z.begin());
}

void SparseFisherPreconditioner::multiply(std::span<const double> in, std::span<double> out) {
  cholmod_common* c = cholmod_->common.get();
  std::copy(in.begin(), in.end(), static_cast<double*>(cholmod_->rhs->x));
  double one[2] = {1, 0}, zero[2] = {0, 0};
  if (!cholmod_sdmult(cholmod_->matrix.get(), 0, one, zero, cholmod_->rhs.get(), cholmod_->product.get(), c))
    fail("sdmult", *c);
  std::copy_n(static_cast<const double*>(cholmod_->product->x), out.size(), out.begin());
}

CrossAttributeFillIn analyze_cross_attribute_fill_in(const Dataset& data, std::span<const std::uint32_t> sequences,
                                                     const FeatureIndex& index) {
  const double start_cpu = cpu_now();
  CrossAttributeFillIn result;
  result.features = index.feature_count();
  std::size_t items = 0;
  std::vector<std::int32_t> column{0}, rows, item_rows;
  std::vector<std::uint32_t> ids;
  for (const auto s : sequences) {
    data.decode_attributes(s, ids);
    const std::uint64_t origin = data.item_begin[data.sequence_begin[s]];
    for (auto i = data.sequence_begin[s]; i < data.sequence_begin[s + 1]; ++i, ++items) {
      item_rows.clear();
      for (auto k = data.item_begin[i]; k < data.item_begin[i + 1]; ++k) {
        const std::uint32_t a = ids[k - origin];
        for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
          item_rows.push_back(static_cast<std::int32_t>(p));
      }
      std::sort(item_rows.begin(), item_rows.end());
      item_rows.erase(std::unique(item_rows.begin(), item_rows.end()), item_rows.end());
      rows.insert(rows.end(), item_rows.begin(), item_rows.end());
      column.push_back(static_cast<std::int32_t>(rows.size()));
    }
  }
  result.incidence_nonzeros = rows.size();
  CholmodCommon common;
  cholmod_common* c = common.get();
  c->supernodal = CHOLMOD_SIMPLICIAL;
  c->nmethods = 1;
  c->method[0].ordering = CHOLMOD_COLAMD;  // orders A A' without forming it
  Sparse a(c);
  a.reset(cholmod_allocate_sparse(result.features, items, rows.size(), 1, 1, 0, CHOLMOD_PATTERN, c));
  if (!a.get()) fail("allocate_sparse", *c);
  std::copy(column.begin(), column.end(), static_cast<std::int32_t*>(a->p));
  std::copy(rows.begin(), rows.end(), static_cast<std::int32_t*>(a->i));
  Factor symbolic(c);
  symbolic.reset(cholmod_analyze(a.get(), c));
  if (!symbolic.get()) fail("analyze", *c);
  result.factor_nonzeros = c->lnz;
  result.factor_flops = c->fl;
  result.analyze_seconds = cpu_now() - start_cpu;
  return result;
}

}  // namespace explica::crf
