// The trust-region Newton trainer (L2 only): the batch objective of crf/chain_objective.hpp
// minimised by TRON (crf/trust_region_newton.hpp) with exact Hessian-vector products
// (crf/chain_hessian.hpp), CG preconditioned by a CHOLMOD-factored sparse Fisher matrix
// (crf/sparse_fisher_preconditioner.hpp).  explica's own; CRFsuite has no Newton trainer.
#include <cmath>
#include <fmt/core.h>
#include <limits>
#include <memory>

#include "crf/chain_hessian.hpp"
#include "crf/chain_objective.hpp"
#include "crf/sparse_fisher_preconditioner.hpp"
#include "crf/training_algorithm.hpp"
#include "crf/trust_region_newton.hpp"

namespace explica::crf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class NewtonTrainer final : public TrainingAlgorithm {
 public:
  const char* name() const override { return Algorithm::newton; }
  const char* description() const override {
    return "trust-region Newton (L2 only), CG preconditioned by a sparse Fisher matrix";
  }
  const std::vector<AlgorithmParameter>& parameters() const override {
    static const std::vector<AlgorithmParameter> list = {
        {"c2", "Coefficient for L2 regularization."},
        {"max_iterations", "The maximum number of Newton iterations (0: no limit).", kNaN},
        {"epsilon", "Epsilon for testing the convergence of the objective.", kNaN},
        {"period", "The duration of iterations to test the stopping criterion."},
        {"delta", "The threshold for the stopping criterion (relative improvement over ${period} iterations).", kNaN},
        {"cg_tolerance", "CG stops at this fraction of its initial (preconditioned) residual.", kNaN, false, {}, false},
        {"preconditioner", "The CG preconditioner: cholmod (sparse Fisher matrix) or none.", kNaN, false, {}, false},
    };
    return list;
  }
  void validate(const TrainerOptions& options) const override {
    if (options.c1 > 0)
      throw std::invalid_argument(
          "algorithm newton needs a smooth objective, but c1 > 0 adds an L1 term: use algorithm=lbfgs (OWL-QN) "
          "for L1, or c1=0");
  }
  std::vector<formats::KeyValue> key_values(const TrainerOptions& o, const TrainingReport& r) const override {
    auto out = batch_key_values(o, r);
    out.push_back({"cg_tolerance", fmt::format("{}", o.cg_tolerance)});
    out.push_back({"preconditioner", o.preconditioner ? "cholmod" : "none"});
    out.push_back({"hessian_products", fmt::format("{}", r.hessian_products)});
    return out;
  }

  TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& w) const override {
    const TrainerOptions& options = problem.options;
    std::vector<std::uint32_t> sequences(problem.sequences.begin(), problem.sequences.end());
    ChainObjective objective(problem.data, sequences, problem.index, options.c2, options.threads, problem.disabled);
    ChainHessian hessian(problem.data, std::move(sequences), problem.index, options.c2, options.threads,
                         problem.disabled);
    std::unique_ptr<SparseFisherPreconditioner> fisher;
    if (options.preconditioner) fisher = std::make_unique<SparseFisherPreconditioner>(hessian);
    TrustRegionProblem tr_problem;
    tr_problem.objective = [&](std::span<const double> x, std::span<double> g) { return objective.evaluate(x, g); };
    tr_problem.set_point = [&](std::span<const double> x) {
      hessian.set_point(x);
      if (fisher) fisher->factorize();
    };
    tr_problem.hessian_product = [&](std::span<const double> v, std::span<double> hv) { hessian.multiply(v, hv); };
    if (fisher) tr_problem.precondition = [&](std::span<const double> r, std::span<double> z) { fisher->solve(r, z); };
    TrustRegionOptions tr;
    tr.max_iterations = problem.max_iterations();
    tr.period = options.period;
    tr.delta = problem.delta();
    tr.epsilon = problem.epsilon();
    tr.cg_tolerance = options.cg_tolerance;
    const auto progress = [&](const IterationInfo& info) {
      TrainingProgress p = batch_progress(info);
      return problem.report(p, info.x);
    };
    const TrustRegionResult r = minimize_trust_region_newton(tr_problem, w, tr, progress);
    TrainingOutcome out;
    out.iterations = r.iterations;
    out.evaluations = r.evaluations;
    out.objective = r.objective;
    out.stop_reason = r.stop_reason;
    out.hessian_products = r.hessian_products;
    if (fisher)
      out.preconditioner_seconds = fisher->statistics().assemble_seconds + fisher->statistics().factorize_seconds;
    return out;
  }
};

}  // namespace

const TrainingAlgorithm& newton_trainer() {
  static const NewtonTrainer trainer;
  return trainer;
}

}  // namespace explica::crf
