// CoNLL-2000 chunking with the 19 standard templates, against the anchors, constants measured
// with CRFsuite 0.12.2 (L-BFGS, its defaults, c2 = 1) on this kind of machine (2 cores, Debian 12):
// 159 iterations, objective 13,139.4, 0.47 CPU s/iteration, 202 MB, chunk F1 93.61, token accuracy
// 95.97, tagging 0.155 M tokens/s.
//
// The data is not in the repository (CoNLL-2000 is derived from the Wall Street Journal part of
// the Penn Treebank, whose licence we do not hold): put NLTK's conll2000 train.txt and test.txt
// (nltk_data, packages/corpora/conll2000.zip) in datasets/conll2000/, or give --data DIR.  Without
// them the benchmark says so and exits 2.
//
//   build-*/tests/bench/crf_bench [--data DIR] [--threads-full N] [--probe-iterations K] [--algorithm lbfgs|newton]
//                                 [--max_iterations N] [--sentences N] [--model-out PATH] [--model-in PATH]
//                                 [--reference-objective F] [--fill-in-study 1] [--OPTION VALUE ...]
//
// Any other --OPTION VALUE (or --OPTION=VALUE) is a trainer option (crf/trainer.hpp
// set_trainer_option), e.g. --feature.possible_transitions 0 --feature.start_end 0 for CRFsuite's
// feature set; an unknown one, or an argument that is not such a pair, exits 2.  --help lists them.
// --model-in PATH skips training and measures tagging (3.) with that model.
//
// 1. trains to convergence on N threads (default 1), printing progress, CPU seconds (getrusage,
//    all threads) and wall seconds, and the CPU and wall seconds at which the objective first came
//    within 0.1 % of, and reached, the reference objective F (default: this run's final one; give
//    L-BFGS's to compare trainers); --fill-in-study 1 first measures the Newton trainer's Fisher
//    preconditioner (block diagonal by attribute) and what cholmod_analyze predicts with
//    cross-attribute blocks; 2. re-runs the first K iterations (default 20) on 1 and 2
//    threads to give per-iteration CPU and wall time and to check the objectives are
//    bit-identical; 3. tags the test set with the model loaded (Viterbi only, then with string
//    lookup of every attribute), and scores it with conlleval's chunk F1 and token accuracy;
//    4. saves and reloads the model, timing the load.  The machine is shared, so wall times are
//    noisy: compare CPU seconds.
#include <fmt/core.h>
#include <sys/resource.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "crf/chain_hessian.hpp"
#include "crf/chain_objective.hpp"
#include "pipelines/commands/conll2000_chunking.hpp"
#include "crf/metrics.hpp"
#include "crf/model_file.hpp"
#include "crf/sparse_fisher_preconditioner.hpp"
#include "crf/trainer.hpp"
#include "tests/bench/bench_command_line.hpp"

using namespace explica::crf;
using explica::cli::ConllToken;
using explica::cli::conll2000_items;
using explica::cli::read_conll2000;
using explica::cli::read_conll2000_dataset;

namespace {

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Probe {
  double cpu_per_iteration = 0, wall_per_iteration = 0;
  std::vector<double> objectives;
};

Probe probe(const Dataset& train, const TrainerOptions& base, unsigned threads, int iterations) {
  TrainerOptions o = base;
  o.threads = threads;
  o.max_iterations = iterations;
  Probe p;
  o.on_iteration = [&](const TrainingProgress& progress) {
    p.objectives.push_back(progress.objective);
    return true;
  };
  const double c0 = cpu_seconds(), w0 = wall_seconds();
  TrainingReport report;
  Model m = explica::crf::train(train, all_sequences(train), o, nullptr, &report);
  p.cpu_per_iteration = (cpu_seconds() - c0) / report.iterations;
  p.wall_per_iteration = (wall_seconds() - w0) / report.iterations;
  return p;
}

// Where the objective stood after each iteration, for the time to reach a reference objective.
struct TrajectoryPoint {
  int iteration = 0;
  double objective = 0, cpu = 0, wall = 0;
};

void print_time_to(const std::vector<TrajectoryPoint>& trajectory, double reference) {
  auto first_within = [&](double factor) -> const TrajectoryPoint* {
    for (const auto& p : trajectory)
      if (p.objective <= reference * factor) return &p;
    return nullptr;
  };
  for (const auto& [name, factor] : {std::pair{"within 0.1 % of", 1.001}, std::pair{"at or below", 1.0}}) {
    if (const TrajectoryPoint* p = first_within(factor))
      fmt::print("  {} the reference objective {:.2f}: iteration {}, {:.1f} CPU s, {:.1f} wall s\n", name, reference,
                 p->iteration, p->cpu, p->wall);
    else
      fmt::print("  {} the reference objective {:.2f}: never\n", name, reference);
  }
}

// The Newton trainer's preconditioner on this data at w = 0, and the cross-attribute alternative.
void fill_in_study(const Dataset& train, const TrainerOptions& options) {
  const auto sequences = all_sequences(train);
  const FeatureIndex index = build_feature_index(train, sequences, options.features);
  const auto disabled = disabled_features(train, sequences, index, options.features);
  ChainHessian hessian(train, sequences, index, options.c2, options.threads, disabled);
  SparseFisherPreconditioner fisher(hessian);
  hessian.set_point(std::vector<double>(index.feature_count(), 0.0));
  fisher.factorize();
  const auto& st = fisher.statistics();
  fmt::print("Fisher preconditioner, block diagonal by attribute: {} features, nnz(M) {} (lower), nnz(L) {:.0f}, "
             "dense transition block {}; analyze {:.2f} CPU s, assemble {:.2f} CPU s, factorize {:.3f} CPU s\n",
             st.dimension, st.matrix_nonzeros, st.factor_nonzeros, st.transition_block, st.analyze_seconds,
             st.assemble_seconds, st.factorize_seconds);
  const auto cross = analyze_cross_attribute_fill_in(train, sequences, index);
  fmt::print("with cross-attribute blocks (same-item couplings): nnz(A) {}, predicted nnz(L) {:.4g} ({:.1f} GB as "
             "doubles + ints), {:.3g} flops per factorization; analyze {:.1f} CPU s\n",
             cross.incidence_nonzeros, cross.factor_nonzeros, cross.factor_nonzeros * 12 / 1e9, cross.factor_flops,
             cross.analyze_seconds);
  std::fflush(stdout);
}

void measure_tagging(const Model& model, const std::string& dir) {
  std::vector<std::vector<TextItem>> test;
  read_conll2000(dir + "test.txt", [&](const std::vector<ConllToken>& s) { test.push_back(conll2000_items(s)); });
  std::vector<EncodedSequence> encoded(test.size());
  std::size_t test_tokens = 0;
  double c0 = cpu_seconds();
  for (std::size_t s = 0; s < test.size(); ++s) {
    for (const auto& item : test[s]) {
      const auto attributes = item.attributes();
      model.encode_item(attributes, encoded[s]);
    }
    test_tokens += test[s].size();
  }
  const double encode_cpu = cpu_seconds() - c0;
  TaggingEvaluator evaluator;
  std::vector<std::uint32_t> labels;
  std::vector<std::vector<std::uint32_t>> predicted(test.size());
  c0 = cpu_seconds();
  for (int repeat = 0; repeat < 5; ++repeat)
    for (std::size_t s = 0; s < test.size(); ++s) model.tag(encoded[s], predicted[s]);
  const double tag_cpu = (cpu_seconds() - c0) / 5;
  for (std::size_t s = 0; s < test.size(); ++s) {
    std::vector<std::string> gold, guess;
    for (std::size_t t = 0; t < test[s].size(); ++t) {
      gold.push_back(test[s][t].label);
      guess.emplace_back(model.label_name(predicted[s][t]));
    }
    evaluator.add(gold, guess);
  }
  const auto& chunks = evaluator.chunks();
  fmt::print("test: {} sentences, {} tokens\n", test.size(), test_tokens);
  fmt::print("  chunk F1 {:.2f} (P {:.2f}, R {:.2f}; CRFsuite 93.61, goal >= 93.5)\n", 100 * chunks.f1(),
             100 * chunks.precision(), 100 * chunks.recall());
  fmt::print("  token accuracy {:.2f} (CRFsuite 95.97, goal >= 95.9)\n", 100 * evaluator.accuracy());
  fmt::print("  tagging {:.3f} M tokens/s Viterbi on encoded items, {:.3f} M tokens/s including attribute lookup "
             "(CRFsuite 0.155, goal >= 0.3)\n",
             test_tokens / tag_cpu / 1e6, test_tokens / (tag_cpu + encode_cpu) / 1e6);

}

}  // namespace

int main(int argc, char** argv) {
  unsigned full_threads = 1;
  int probe_iterations = 20;
  std::size_t sentences = 0;
  std::string model_out = "/tmp/crf_bench_conll2000.model";
  std::string model_in;  // --model-in: skip training, measure tagging with this model
  double reference_objective = 0;  // --reference-objective: 0 = this run's final objective
  bool study = false;
  std::string data = std::string(EXPLICA_SOURCE_DIR) + "/datasets/conll2000";
  TrainerOptions options;  // CRFsuite defaults: L-BFGS, c2 = 1, m = 6, period 10, delta 1e-5
  CLI::App app{
      "CoNLL-2000 chunking with the 19 standard templates, against CRFsuite's anchors (159 iterations, objective "
      "13,139.4, 0.47 CPU s/iteration, 202 MB, chunk F1 93.61, token accuracy 95.97, tagging 0.155 M tokens/s). "
      "1. Trains to convergence on --threads-full threads, printing progress, CPU and wall seconds, and when the "
      "objective first came within 0.1 % of, and reached, the reference objective; 2. re-runs the first "
      "--probe-iterations iterations on 1 and 2 threads for per-iteration CPU and wall time and checks the "
      "objectives are bit-identical; 3. tags the test set (Viterbi only, then with attribute lookup) and scores "
      "chunk F1 and token accuracy; 4. saves and reloads the model, timing the load. Wall times are noisy on a "
      "shared machine: compare CPU seconds.",
      "crf_bench"};
  app.add_option("--threads-full", full_threads, "threads for the full training run")
      ->check(CLI::Range(1u, 256u))
      ->capture_default_str();
  app.add_option("--probe-iterations", probe_iterations,
                 "iterations re-run on 1 and 2 threads for the per-iteration cost (0: skip)")
      ->check(explica::bench::at_least(0))
      ->capture_default_str();
  app.add_option("--sentences", sentences, "training sentences to read (0: all)")
      ->check(explica::bench::at_least<std::size_t>(0))
      ->capture_default_str();
  app.add_option("--model-out", model_out, "where to save the trained model")->capture_default_str();
  app.add_option("--model-in", model_in, "skip training: load this model and measure tagging only");
  app.add_option("--reference-objective", reference_objective,
                 "objective for the time-to-reach figures (0: this run's final one; give L-BFGS's to compare trainers)")
      ->capture_default_str();
  app.add_option("--fill-in-study", study,
                 "1: first measure the Newton trainer's Fisher preconditioner (block diagonal by attribute) and what "
                 "cholmod_analyze predicts with cross-attribute blocks")
      ->capture_default_str();
  explica::bench::add_data_option(app, data, "folder holding CoNLL-2000's train.txt and test.txt");
  const TrainerOptions defaults;
  app.footer(fmt::format(
      "Any other --OPTION VALUE is a trainer option (crf/trainer.hpp set_trainer_option), applied in order; "
      "defaults are CRFsuite's: --algorithm lbfgs|newton (lbfgs), --c1 {:g}, --c2 {:g}, --num_memories {}, "
      "--max_iterations {} (0: until a stopping rule fires), --period {}, --delta {}, --epsilon {}, "
      "--max_linesearch {}, --feature.possible_states {:d}, --feature.possible_transitions {:d}, "
      "--feature.start_end {:d}, --cg_tolerance {:g} and --preconditioner cholmod|none (cholmod) for newton. "
      "CRFsuite's feature set: --feature.possible_transitions 0 --feature.start_end 0.",
      defaults.c1, defaults.c2, defaults.memory, trainer_option_value(defaults, "max_iterations"), defaults.period,
      trainer_option_value(defaults, "delta"), trainer_option_value(defaults, "epsilon"), defaults.max_line_search, defaults.features.all_state_pairs,
      defaults.features.all_transitions, defaults.features.start_end_transitions, defaults.cg_tolerance));
  app.allow_extras();
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  // What CLI11 did not recognise, in order: trainer options as --OPTION VALUE (or --OPTION=VALUE) pairs.
  const std::vector<std::string> extras = app.remaining();
  for (std::size_t i = 0; i < extras.size(); ++i) {
    const std::string& flag = extras[i];
    if (flag.size() < 3 || flag.compare(0, 2, "--") != 0 || flag[2] == '-' || flag[2] == '=') {
      fmt::print(stderr, "crf_bench: unexpected argument '{}' (trainer options are --OPTION VALUE; see --help)\n",
                 flag);
      return explica::bench::kExitBadUsage;
    }
    std::string name = flag.substr(2), value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
    } else if (i + 1 < extras.size() && extras[i + 1].compare(0, 2, "--") != 0) {
      value = extras[++i];
    } else {
      fmt::print(stderr, "crf_bench: trainer option {} needs a value (see --help)\n", flag);
      return explica::bench::kExitBadUsage;
    }
    try {
      set_trainer_option(options, name, value);
    } catch (const std::invalid_argument& e) {
      fmt::print(stderr, "crf_bench: {}\n", e.what());
      return explica::bench::kExitBadUsage;
    }
  }
  if (const auto code = explica::bench::missing_data(
          "crf_bench", data, model_in.empty() ? std::vector<std::string>{"train.txt", "test.txt"} : std::vector<std::string>{"test.txt"},
          "put NLTK's CoNLL-2000 files there (nltk_data packages/corpora/conll2000.zip: train.txt, test.txt)"))
    return *code;
  const std::string dir = data + "/";
  if (!model_in.empty()) {
    const double load_start = wall_seconds(), load_cpu = cpu_seconds();
    const Model model = load_model(model_in);
    fmt::print("loaded {} in {:.1f} ms wall, {:.1f} ms CPU\n", model_in, 1000 * (wall_seconds() - load_start),
               1000 * (cpu_seconds() - load_cpu));
    measure_tagging(model, dir);
    fmt::print("peak RSS {:.0f} MB\n", peak_rss_mb());
    return 0;
  }
  double c0 = cpu_seconds(), w0 = wall_seconds();
  Dataset train = read_conll2000_dataset(dir + "train.txt", sentences);
  fmt::print("read train: {} sentences, {} tokens, {} attributes, {} labels ({:.2f} CPU s)\n", train.sequence_count(),
             train.item_count(), train.attributes.size(), train.labels.size(), cpu_seconds() - c0);

  // 1. Full training.
  options.threads = full_threads;
  if (study) fill_in_study(train, options);
  std::vector<TrajectoryPoint> trajectory;
  const bool newton = options.algorithm == Algorithm::newton;
  c0 = cpu_seconds();
  w0 = wall_seconds();
  options.on_iteration = [&](const TrainingProgress& p) {
    trajectory.push_back({p.iteration, p.objective, cpu_seconds() - c0, wall_seconds() - w0});
    if (newton || p.iteration % 10 == 0 || p.iteration < 3)
      fmt::print("  iter {:4d}  objective {:.4f}  improvement {:.3g}  evaluations {}  {:.1f} s\n", p.iteration,
                 p.objective, p.improvement, p.evaluations, wall_seconds() - w0);
    std::fflush(stdout);
    return true;
  };
  TrainingReport report;
  Model model = explica::crf::train(train, all_sequences(train), options, nullptr, &report);
  const double train_cpu = cpu_seconds() - c0, train_wall = wall_seconds() - w0;
  const double training_rss = peak_rss_mb();
  fmt::print("trained ({}, {} thread(s)): {} features, {} iterations, {} evaluations, {} Hessian-vector products, "
             "stop: {}\n",
             report.algorithm, full_threads, report.features, report.iterations, report.evaluations,
             report.hessian_products, report.stop_reason);
  fmt::print("  final objective {:.2f}  (CRFsuite 13139.4: {:+.3f} %)\n", report.objective,
             100.0 * (report.objective - 13139.4) / 13139.4);
  fmt::print("  peak RSS after reading the data and training {:.0f} MB (CRFsuite 202, goal <= 250)\n", training_rss);
  fmt::print("  train CPU {:.1f} s, wall {:.1f} s, CPU s/iteration {:.3f} (CRFsuite 0.47), CPU s/evaluation {:.3f}\n",
             train_cpu, train_wall, train_cpu / report.iterations, train_cpu / report.evaluations);
  if (newton) fmt::print("  of which the CHOLMOD preconditioner (assemble + factorize) {:.1f} CPU s\n", report.preconditioner_seconds);
  print_time_to(trajectory, reference_objective > 0 ? reference_objective : report.objective);

  measure_tagging(model, dir);

  // 4. Model file.
  c0 = cpu_seconds();
  save_model(model_out, model, report.key_values(options));
  const double save_cpu = cpu_seconds() - c0;
  w0 = wall_seconds();
  Model loaded = load_model(model_out);
  fmt::print("model file {}: save {:.3f} CPU s, load {:.1f} ms wall, identical weights: {}\n", model_out, save_cpu,
             1000 * (wall_seconds() - w0), loaded.weights() == model.weights() ? "yes" : "NO");
  fmt::print("peak RSS with the test set, a saved and a reloaded model also in memory {:.0f} MB\n", peak_rss_mb());

  // 2. Per-iteration cost on 1 and 2 threads.
  if (probe_iterations > 0) {
    TrainerOptions base = options;
    base.on_iteration = nullptr;
    const Probe one = probe(train, base, 1, probe_iterations);
    const Probe two = probe(train, base, 2, probe_iterations);
    fmt::print("first {} iterations: 1 thread {:.3f} CPU s/iteration ({:.3f} wall); 2 threads {:.3f} CPU s/iteration, "
               "{:.3f} wall s/iteration (goals 0.40 CPU, 0.25 wall)\n",
               probe_iterations, one.cpu_per_iteration, one.wall_per_iteration, two.cpu_per_iteration,
               two.wall_per_iteration);
    fmt::print("objectives on 1 and 2 threads bit-identical: {}\n", one.objectives == two.objectives ? "yes" : "NO");
  }
  return 0;
}
