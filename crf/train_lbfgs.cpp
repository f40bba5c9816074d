// The L-BFGS trainer (OWL-QN when c1 > 0): minimises the batch objective NLL + c2 ||w||^2
// (+ c1 ||w||_1) of crf/chain_objective.hpp with crf/quasi_newton.hpp, CRFsuite's
// train_lbfgs.c behind the trainer interface (crf/training_algorithm.hpp).
//
// linesearch: CRFsuite's names are accepted (sklearn-crfsuite passes them), but explica has one
// line search, the backtracking Armijo search of crf/quasi_newton.hpp, whichever is named: the
// objective is convex and every accepted step has s'y > 0, so More-Thuente's curvature test
// would change the path, not the optimum.  The name is written into the model file when it is
// not the default.
#include <cmath>
#include <limits>

#include "crf/chain_objective.hpp"
#include "crf/quasi_newton.hpp"
#include "crf/training_algorithm.hpp"

namespace explica::crf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class LbfgsTrainer final : public TrainingAlgorithm {
 public:
  const char* name() const override { return Algorithm::lbfgs; }
  const char* description() const override { return "L-BFGS (OWL-QN with c1 > 0) on the batch objective"; }
  const std::vector<AlgorithmParameter>& parameters() const override {
    static const std::vector<AlgorithmParameter> list = {
        {"c1", "Coefficient for L1 regularization."},
        {"c2", "Coefficient for L2 regularization."},
        {"max_iterations", "The maximum number of iterations for L-BFGS optimization (0: no limit).", kNaN},
        {"num_memories", "The number of limited memories for approximating the inverse hessian matrix."},
        {"epsilon", "Epsilon for testing the convergence of the objective.", kNaN},
        {"period", "The duration of iterations to test the stopping criterion."},
        {"delta", "The threshold for the stopping criterion; an L-BFGS iteration stops when the\n"
                  "improvement of the log likelihood over the last ${period} iterations is no\n"
                  "greater than this threshold.", kNaN},
        {"linesearch", "The line search algorithm used in L-BFGS updates:\n"
                       "{   'MoreThuente': More and Thuente's method,\n"
                       "    'Backtracking': Backtracking method with regular Wolfe condition,\n"
                       "    'StrongBacktracking': Backtracking method with strong Wolfe condition\n"
                       "}\n"
                       "(explica runs its backtracking Armijo line search for each of them)"},
        {"max_linesearch", "The maximum number of trials for the line search algorithm."},
    };
    return list;
  }
  std::vector<formats::KeyValue> key_values(const TrainerOptions& o, const TrainingReport& r) const override {
    return batch_key_values(o, r);
  }

  TrainingOutcome train(const TrainingProblem& problem, std::vector<double>& w) const override {
    const TrainerOptions& options = problem.options;
    std::vector<std::uint32_t> sequences(problem.sequences.begin(), problem.sequences.end());
    ChainObjective objective(problem.data, std::move(sequences), problem.index, options.c2, options.threads,
                             problem.disabled);
    QuasiNewtonOptions qn;
    qn.max_iterations = problem.max_iterations();
    qn.period = options.period;
    qn.delta = problem.delta();
    qn.epsilon = problem.epsilon();
    qn.memory = options.memory;
    qn.c1 = options.c1;
    qn.max_line_search = options.max_line_search;
    int evaluations = 0;
    const auto progress = [&](const IterationInfo& info) {
      TrainingProgress p = batch_progress(info);
      p.line_search_trials = info.evaluations - evaluations;
      evaluations = info.evaluations;
      return problem.report(p, info.x);
    };
    const auto f = [&](std::span<const double> x, std::span<double> g) { return objective.evaluate(x, g); };
    const QuasiNewtonResult r = minimize_quasi_newton(f, w, qn, progress);
    TrainingOutcome out;
    out.algorithm = options.c1 > 0 ? "owlqn" : "lbfgs";
    out.iterations = r.iterations;
    out.evaluations = r.evaluations;
    out.objective = r.objective;
    out.stop_reason = r.stop_reason;
    return out;
  }
};

}  // namespace

const TrainingAlgorithm& lbfgs_trainer() {
  static const LbfgsTrainer trainer;
  return trainer;
}

}  // namespace explica::crf
