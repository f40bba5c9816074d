// FF-EXPD's cost per node evaluation beside plain FF's, on the same generated rover problems
// (issue 17 goal: an FF-EXPD evaluation costs <= 1.5x a plain FF one; issue 26: on the wider set,
// --problems 60 --repeat 5, every run), and the plan-length ratio.
//
//   build-*/tests/bench/ffexpd_bench [--problems N (20)] [--max-hidden H (6)] [--train N (200)]
//                                    [--alpha A (1)] [--mode theta|beta|both (theta)] [--seed S (1)]
//                                    [--repeat R (3)] [--model PATH (train one; else load it)]
//                                    [--save-model PATH] [--runs ff,expd,scratch (all)]
//
// 1. trains a CRF on N rover plans (FF plans for G', hidden goals 1-3, ground-truth labels,
//    the paper's templates, pair labels) or loads one; 2. per problem, runs plain FF and
//    FF-EXPD (incremental, and once from scratch for the ratio the incremental state saves),
//    R times each (plain FF = the "ff" configuration: layered relaxed plans on these unit-cost
//    tasks), taking CPU time per evaluation (getrusage); 3. prints evaluations, plan lengths,
//    predicted θ/β of each plan, evaluations/s and the cost ratio.  One thread: the machine is
//    shared, so compare CPU seconds, not wall time.
// For a profile of one kind of run alone: train once with --save-model, then
//   perf record --call-graph dwarf ffexpd_bench --model PATH --runs expd --repeat 20
// (--runs leaves out the others' searches; the figures it cannot compute print as 0).
#include <fmt/core.h>
#include <sys/resource.h>

#include <algorithm>
#include <string>
#include <vector>

#include "crf/model_file.hpp"
#include "formats/memory_stream.hpp"
#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "stages/explicability_evaluator.hpp"
#include "stages/featurize.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/rover/rover_generator.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/score.hpp"
#include "stages/solve.hpp"
#include "stages/train.hpp"
#include "tests/bench/bench_command_line.hpp"

using namespace explica;

namespace {

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

crf::Model train_model(int count, std::uint64_t seed) {
  stages::rover::RoverGeneratorParameters parameters;
  parameters.max_hidden = 3;
  stages::rover::RoverProblemGenerator generator(parameters, seed);
  stages::rover::RoverDistanceCache cache;
  stages::SolveParameters solve;
  std::vector<formats::FeatureSequence> sequences;
  for (int i = 0; i < count; ++i) {
    formats::LabeledPlan lp;
    lp.plan = stages::solve_problem(generator.problem(static_cast<std::uint64_t>(i)), solve);
    if (lp.plan.status != "solved") continue;
    lp.labels = stages::rover::label_rover_plan(generator.layout(static_cast<std::uint64_t>(i)), lp.plan.actions, cache);
    const auto task = planner::load_task(lp.plan.problem.domain_pddl, "d", lp.plan.problem.problem_pddl, "p");
    sequences.push_back(stages::featurize_plan(lp, task, {stages::FeatureTemplates::parse("paper"),
                                                          stages::LabelScheme::Pair}));
  }
  formats::VectorSource<formats::FeatureSequence> in(std::move(sequences));
  crf::TrainerOptions options;
  options.max_iterations = 100;
  return stages::train(in, options).model;
}

struct Run {
  std::vector<planner::OperatorId> plan;
  std::uint64_t evaluations = 0;
  double cpu = 0;
};

double per_evaluation(const Run& run) { return run.evaluations ? 1e6 * run.cpu / double(run.evaluations) : 0.0; }
double rate(std::uint64_t evaluations, double cpu) { return cpu > 0 ? double(evaluations) / cpu : 0.0; }
double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

template <class MakeEvaluator>
Run run_ehc(const planner::Task& task, MakeEvaluator make, int repeat) {
  Run best;
  for (int r = 0; r < repeat; ++r) {
    auto evaluator = make();
    const double t0 = cpu_seconds();
    const auto result = planner::enforced_hill_climbing(task, *evaluator);
    const double t = cpu_seconds() - t0;
    if (r == 0 || t < best.cpu) best = {result.plan, result.counters.evaluations, t};
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int problems = 20, max_hidden = 6, train_count = 200, repeat = 3;
  double alpha = 1.0;
  std::string mode = "theta", model_path, save_model_path, runs = "ff,expd,scratch";
  std::uint64_t seed = 1;
  CLI::App app{
      "FF-EXPD's cost per node evaluation beside plain FF's, on the same generated rover problems (goal: an "
      "FF-EXPD evaluation costs <= 1.5x a plain FF one), and the plan-length ratio. Trains a CRF on --train rover "
      "plans (FF plans for G', hidden goals 1-3, ground-truth labels, the paper's templates, pair labels) or loads "
      "--model; per problem runs plain FF (layered relaxed plans) and FF-EXPD (incremental, and once from scratch) "
      "--repeat times each, taking CPU time per evaluation; prints evaluations, plan lengths, predicted theta/beta "
      "of each plan, evaluations/s and the cost ratio. One thread: compare CPU seconds, not wall time.",
      "ffexpd_bench"};
  app.add_option("--problems", problems, "generated rover problems to plan")
      ->check(bench::at_least(0))
      ->capture_default_str();
  app.add_option("--max-hidden", max_hidden, "the generator's maximum number of hidden goals")
      ->check(bench::at_least(0))
      ->capture_default_str();
  app.add_option("--train", train_count, "rover plans to train the CRF on (unless --model)")
      ->check(bench::at_least(1))
      ->capture_default_str();
  app.add_option("--alpha", alpha, "weight of the explicability term in FF-EXPD's objective")->capture_default_str();
  app.add_option("--mode", mode, "explicability measure FF-EXPD steers by")
      ->check(CLI::IsMember({"theta", "beta", "both"}))
      ->capture_default_str();
  app.add_option("--seed", seed, "seed of the problem generator (training uses seed + 1000)")->capture_default_str();
  app.add_option("--repeat", repeat, "runs of plain FF and of incremental FF-EXPD per problem")
      ->check(bench::at_least(1))
      ->capture_default_str();
  app.add_option("--model", model_path, "load this CRF model file instead of training one");
  app.add_option("--save-model", save_model_path, "write the model (trained or loaded) to this file, for --model");
  app.add_option("--runs", runs,
                 "the searches to run, a comma list of ff (plain FF), expd (incremental FF-EXPD), scratch (FF-EXPD "
                 "from scratch): fewer for a profile of one; figures of the others print as 0")
      ->capture_default_str();
  if (const auto code = bench::parse_command_line(app, argc, argv)) return *code;
  const double t_train = cpu_seconds();
  const crf::Model model = model_path.empty() ? train_model(train_count, seed + 1000) : crf::load_model(model_path);
  if (!save_model_path.empty()) crf::save_model(save_model_path, model);
  bool run_ff = false, run_expd = false, run_scratch = false;
  for (std::size_t begin = 0; begin <= runs.size();) {
    const std::size_t end = std::min(runs.find(',', begin), runs.size());
    const std::string name = runs.substr(begin, end - begin);
    if (name == "ff") run_ff = true;
    else if (name == "expd") run_expd = true;
    else if (name == "scratch") run_scratch = true;
    else {
      fmt::print(stderr, "--runs: unknown search '{}' (ff, expd, scratch)\n", name);
      return 2;
    }
    begin = end + 1;
  }
  fmt::print("model: {} labels, {} active features ({:.1f} CPU s to {})\n", model.label_count(),
             model.active_features(), cpu_seconds() - t_train, model_path.empty() ? "train" : "load");

  const stages::ExplicabilityModel m{&model, stages::FeatureTemplates::parse("paper"), stages::LabelScheme::Pair};
  const stages::ExplicabilityObjective objective{stages::parse_explicability_mode(mode), alpha};
  stages::rover::RoverGeneratorParameters parameters;
  parameters.max_hidden = max_hidden;
  stages::rover::RoverProblemGenerator generator(parameters, seed);

  std::uint64_t ff_evals = 0, expd_evals = 0, scratch_evals = 0;
  double ff_cpu = 0, expd_cpu = 0, scratch_cpu = 0, theta_ff = 0, theta_expd = 0, beta_ff = 0, beta_expd = 0;
  std::size_t ff_length = 0, expd_length = 0;
  int solved = 0;
  fmt::print("{:>10} {:>7} {:>7} {:>6} {:>6} {:>7} {:>7} {:>9} {:>9}\n", "problem", "ff_ev", "expd_ev", "ff_len",
             "ex_len", "θ_ff", "θ_expd", "ff_us/ev", "ex_us/ev");
  for (int k = 0; k < problems; ++k) {
    const formats::Problem problem = generator.problem(static_cast<std::uint64_t>(k));
    const auto task = planner::load_task(problem.domain_pddl, "d", problem.problem_pddl, "p");
    const auto make_ff = [&] {
      return std::make_unique<planner::FfEvaluator>(task, std::nullopt, planner::FfEvaluator::Extraction::layered);
    };
    const auto make_expd = [&](bool incremental) {
      return [&, incremental] {
        return std::make_unique<stages::ExplicabilityEvaluator>(task, problem.public_goal, m, objective, incremental);
      };
    };
    // One search a run left out: its plan and figures come from one that ran (or are empty).
    const Run ff = run_ff ? run_ehc(task, make_ff, repeat) : Run{};
    const Run expd = run_expd ? run_ehc(task, make_expd(true), repeat) : Run{};
    const Run scratch = run_scratch ? run_ehc(task, make_expd(false), 1) : Run{};
    const auto& ff_plan = run_ff ? ff.plan : (run_expd ? expd.plan : scratch.plan);
    const auto& expd_plan = run_expd ? expd.plan : (run_scratch ? scratch.plan : ff.plan);
    if (ff_plan.empty() || expd_plan.empty() || !planner::validate_plan(task, planner::operator_names(task, expd_plan)).valid) {
      fmt::print("{:>10} unsolved or invalid\n", problem.problem_id);
      continue;
    }
    ++solved;
    stages::PlanFeaturizer featurizer(task, problem.public_goal, m.templates);
    const auto labels_ff = stages::predict_labels(model, featurizer.featurize(ff_plan), m.scheme);
    const auto labels_expd = stages::predict_labels(model, featurizer.featurize(expd_plan), m.scheme);
    const double tf = stages::measures::explicability(labels_ff), te = stages::measures::explicability(labels_expd);
    theta_ff += tf;
    theta_expd += te;
    beta_ff += stages::measures::predictability(labels_ff);
    beta_expd += stages::measures::predictability(labels_expd);
    ff_length += ff_plan.size();
    expd_length += expd_plan.size();
    ff_evals += ff.evaluations;
    expd_evals += expd.evaluations;
    scratch_evals += scratch.evaluations;
    ff_cpu += ff.cpu;
    expd_cpu += expd.cpu;
    scratch_cpu += scratch.cpu;
    fmt::print("{:>10} {:>7} {:>7} {:>6} {:>6} {:>7.3f} {:>7.3f} {:>9.2f} {:>9.2f}\n", problem.problem_id,
               ff.evaluations, expd.evaluations, ff_plan.size(), expd_plan.size(), tf, te,
               per_evaluation(ff), per_evaluation(expd));
  }
  if (!solved) return 1;
  const double ff_rate = rate(ff_evals, ff_cpu), expd_rate = rate(expd_evals, expd_cpu);
  const double scratch_rate = rate(scratch_evals, scratch_cpu);
  fmt::print("\nsolved {} of {} (mode {}, alpha {:g}, max hidden {})\n", solved, problems, mode, alpha, max_hidden);
  fmt::print("plain FF:            {:>10.0f} evaluations/CPU s  ({:.2f} us each)\n", ff_rate, ratio(1e6, ff_rate));
  fmt::print("FF-EXPD incremental: {:>10.0f} evaluations/CPU s  ({:.2f} us each)\n", expd_rate, ratio(1e6, expd_rate));
  fmt::print("FF-EXPD from scratch:{:>10.0f} evaluations/CPU s  ({:.2f} us each)\n", scratch_rate,
             ratio(1e6, scratch_rate));
  // Anchors: the goal, and the figure of --problems 60 --repeat 5 before issue 26's changes (main
  // 945833e, this machine, load average 3-9: 1.57-1.64x; tests/bench/README.md, "FF-EXPD").
  fmt::print("cost of an FF-EXPD evaluation / plain FF: {:.2f}x (goal <= 1.5x; --problems 60 --repeat 5 before "
             "issue 26: 1.57-1.64x); from scratch / incremental: {:.2f}x\n",
             ratio(ff_rate, expd_rate), ratio(expd_rate, scratch_rate));
  fmt::print("plan length FF-EXPD / FF: {:.3f} ({} vs {} actions)\n", double(expd_length) / double(ff_length),
             expd_length, ff_length);
  fmt::print("mean predicted θ: FF {:.3f}, FF-EXPD {:.3f};  β: FF {:.3f}, FF-EXPD {:.3f}\n", theta_ff / solved,
             theta_expd / solved, beta_ff / solved, beta_expd / solved);
  return 0;
}
