// explica train | tag | cv | crf dump | crf conll2000: the linear-chain CRF from the command line.
#include <fmt/core.h>

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "crf/cross_validation.hpp"
#include "crf/crfsuite_text.hpp"
#include "crf/feature_sequence_data.hpp"
#include "crf/metrics.hpp"
#include "crf/model_file.hpp"
#include "crf/trainer.hpp"
#include "formats/record_file_stream.hpp"
#include "pipelines/commands/conll2000_chunking.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/catalog/stage_catalog.hpp"

namespace explica::cli {
namespace {

struct DataArguments {
  std::string format = "crfsuite";
  std::vector<std::string> files;
};

void add_data_arguments(CLI::App* sub, DataArguments& data) {
  sub->add_option("--format", data.format,
                  "records: FeatureSequence record files (group_id groups CV folds); crfsuite: CRFsuite text "
                  "(LABEL<TAB>attr[:value]..., blank line between sequences; every sequence its own group)")
      ->check(CLI::IsMember({"records", "crfsuite"}))
      ->capture_default_str();
  sub->add_option("DATA", data.files, "data files")->required();
}

crf::Dataset read_dataset(const DataArguments& args) {
  crf::DatasetBuilder builder;
  try {
    for (const auto& file : args.files) {
      if (args.format == "crfsuite") {
        crf::add_crfsuite_file(builder, file);
      } else {
        formats::RecordFileSource<formats::FeatureSequence> source(file);
        formats::FeatureSequence record;
        while (source.next(record)) crf::add_feature_sequence(builder, record);
      }
    }
  } catch (const crf::DataFormatError& e) {
    throw InputError(e.what());
  }
  crf::Dataset data = builder.finish();
  if (data.item_count() == 0) throw InputError("no items in the data");
  return data;
}

crf::TrainerOptions trainer_options(const std::vector<std::string>& parameters, unsigned threads) {
  crf::TrainerOptions options;
  options.threads = threads;
  for (const auto& p : parameters) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) throw InputError("-p expects name=value, got '" + p + "'");
    pipelines::set_checked_trainer_option(options, p.substr(0, eq), p.substr(eq + 1), "option -p");
  }
  return options;
}

void print_progress_to_stderr(crf::TrainerOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.on_iteration = [start](const crf::TrainingProgress& p) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fmt::print(stderr, "iteration {:4d}  objective {:.6g}  improvement {:.3g}  active {}  {:.1f} s\n", p.iteration,
               p.objective, p.improvement, p.active_features, seconds);
    return true;
  };
}

crf::Model load_model_or_input_error(const std::string& path) {
  try {
    return crf::load_model(path);
  } catch (const crf::ModelFileError& e) {
    throw InputError(e.what());
  }
}

struct TrainArguments {
  DataArguments data;
  std::string output;
  std::vector<std::string> parameters;
  unsigned threads = 1;
  std::string resume;
};

int run_train(const TrainArguments& args) {
  crf::TrainerOptions options = trainer_options(args.parameters, args.threads);  // checked before reading data
  const crf::Dataset data = read_dataset(args.data);
  print_progress_to_stderr(options);
  std::unique_ptr<crf::Model> initial;
  if (!args.resume.empty()) initial = std::make_unique<crf::Model>(load_model_or_input_error(args.resume));
  fmt::print(stderr, "training on {} sequences, {} items, {} attributes, {} labels\n", data.sequence_count(),
             data.item_count(), data.attributes.size(), data.labels.size());
  crf::TrainingReport report;
  crf::Model model;
  try {
    model = crf::train(data, crf::all_sequences(data), options, initial.get(), &report);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  auto training = report.key_values(options);
  if (!args.resume.empty()) training.push_back({"resumed_from", args.resume});
  crf::save_model(args.output, model, training);
  fmt::print(stderr, "{}: {} features ({} active), {} iterations, objective {:.6g}, stopped by {}\n", args.output,
             report.features, report.active_features, report.iterations, report.objective, report.stop_reason);
  return kExitOk;
}

struct TagArguments {
  DataArguments data;
  std::string model;
  bool evaluate = false;
  bool quiet = false;
};

int run_tag(const TagArguments& args) {
  const crf::Model model = load_model_or_input_error(args.model);
  crf::TaggingEvaluator evaluator;
  std::vector<std::uint32_t> labels;
  std::string out;
  std::vector<std::string> gold, guess;
  auto emit = [&](const crf::EncodedSequence& encoded, const std::vector<std::string>& gold_labels) {
    model.tag(encoded, labels);
    guess.clear();
    for (const auto y : labels) guess.emplace_back(model.label_name(y));
    if (!args.quiet) {
      for (const auto& g : guess) {
        out += g;
        out += '\n';
      }
      out += '\n';
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
    if (args.evaluate) evaluator.add(gold_labels, guess);
  };
  try {
    for (const auto& file : args.data.files) {
      if (args.data.format == "crfsuite") {
        crf::read_crfsuite_file(file, [&](const std::vector<crf::TextItem>& items) {
          crf::EncodedSequence encoded;
          gold.clear();
          for (const auto& item : items) {
            const auto attributes = item.attributes();
            model.encode_item(attributes, encoded);
            gold.push_back(item.label);
          }
          emit(encoded, gold);
        });
      } else {
        formats::RecordFileSource<formats::FeatureSequence> source(file);
        formats::FeatureSequence record;
        while (source.next(record)) {
          gold.clear();
          for (const auto& item : record.items) gold.push_back(item.label);
          emit(crf::encode_feature_sequence(model, record), gold);
        }
      }
    }
  } catch (const crf::DataFormatError& e) {
    throw InputError(e.what());
  }
  std::fflush(stdout);
  if (args.evaluate) {
    fmt::print("items {}  accuracy {:.4f}  sequences {}  sequence accuracy {:.4f}\n", evaluator.items(),
               evaluator.accuracy(), evaluator.sequences(),
               evaluator.sequences() ? double(evaluator.correct_sequences()) / double(evaluator.sequences()) : 0.0);
    for (const auto& [label, s] : evaluator.labels())
      fmt::print("label {:<12} gold {:6d}  predicted {:6d}  precision {:.4f}  recall {:.4f}  F1 {:.4f}\n", label,
                 s.gold, s.predicted, s.precision(), s.recall(), s.f1());
    fmt::print("macro F1 {:.4f}  chunk (conlleval) precision {:.4f}  recall {:.4f}  F1 {:.4f}\n", evaluator.macro_f1(),
               evaluator.chunks().precision(), evaluator.chunks().recall(), evaluator.chunks().f1());
  }
  return kExitOk;
}

struct CvArguments {
  DataArguments data;
  std::vector<std::string> parameters;
  unsigned threads = 1;
  std::size_t folds = 5;
  std::uint64_t seed = 0;
};

int run_cv(const CvArguments& args) {
  crf::CrossValidationOptions options;
  options.folds = args.folds;
  options.seed = args.seed;
  options.trainer = trainer_options(args.parameters, args.threads);  // checked before reading data
  const crf::Dataset data = read_dataset(args.data);
  options.on_fold = [](std::size_t fold, const crf::TrainingReport& r) {
    fmt::print(stderr, "fold {} trained: {} iterations, objective {:.6g}\n", fold, r.iterations, r.objective);
  };
  crf::CrossValidationResult result;
  try {
    result = crf::cross_validate(data, options);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  for (std::size_t f = 0; f < result.folds.size(); ++f) {
    const auto& r = result.folds[f];
    fmt::print("fold {}  train {} sequences  test {} sequences ({} groups, {} items)  accuracy {:.4f}  chunk F1 {:.4f}\n",
               f, r.train_sequences, r.test_sequences, r.test_groups, r.test_items, r.accuracy, r.chunks.f1());
  }
  fmt::print("accuracy {:.4f} ± {:.4f}  chunk F1 {:.4f} ± {:.4f}  ({} folds, grouped)\n", result.accuracy.mean,
             result.accuracy.sd, result.chunk_f1.mean, result.chunk_f1.sd, result.folds.size());
  for (const auto& [label, s] : result.labels)
    fmt::print("label {:<12} precision {:.4f} ± {:.4f}  recall {:.4f} ± {:.4f}  F1 {:.4f} ± {:.4f}\n", label,
               s.precision.mean, s.precision.sd, s.recall.mean, s.recall.sd, s.f1.mean, s.f1.sd);
  return kExitOk;
}

int run_dump(const std::string& path) {
  std::vector<formats::KeyValue> training;
  crf::Model model;
  try {
    model = crf::load_model(path, &training);
  } catch (const crf::ModelFileError& e) {
    throw InputError(e.what());
  }
  const auto& index = model.index();
  const auto& w = model.weights();
  const std::uint32_t L = model.label_count();
  std::string out;
  out += fmt::format("FILE {}\nLABELS {}\n", path, L);
  for (std::uint32_t y = 0; y < L; ++y) out += fmt::format("  {}: {}\n", y, model.label_name(y));
  out += fmt::format("ATTRIBUTES {}\nFEATURES {} (state {}, active {})\nTRAINING\n", model.attributes().size(),
                     index.feature_count(), index.state_count(), model.active_features());
  for (const auto& kv : training) out += fmt::format("  {} = {}\n", kv.key, kv.value);
  out += "TRANSITIONS\n";
  for (std::uint32_t j = 0; j < L; ++j)
    if (w[index.start_offset() + j] != 0)
      out += fmt::format("  (START) --> {}: {:.6f}\n", model.label_name(j), w[index.start_offset() + j]);
  for (std::uint32_t i = 0; i < L; ++i)
    for (std::uint32_t j = 0; j < L; ++j)
      if (const double v = w[index.transition_offset() + std::size_t{i} * L + j]; v != 0)
        out += fmt::format("  {} --> {}: {:.6f}\n", model.label_name(i), model.label_name(j), v);
  for (std::uint32_t i = 0; i < L; ++i)
    if (w[index.end_offset() + i] != 0)
      out += fmt::format("  {} --> (END): {:.6f}\n", model.label_name(i), w[index.end_offset() + i]);
  out += "STATE FEATURES (non-zero)\n";
  std::fwrite(out.data(), 1, out.size(), stdout);
  out.clear();
  for (std::uint32_t a = 0; a < index.attribute_count(); ++a) {
    for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
      if (w[p] != 0)
        out += fmt::format("  {} --> {}: {:.6f}\n", model.attributes().name(a), model.label_name(index.feature_label[p]),
                           w[p]);
    if (out.size() > (1 << 16)) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return kExitOk;
}

int run_conll2000(const std::string& path) {
  std::string out;
  try {
    read_conll2000(path, [&](const std::vector<ConllToken>& sentence) {
      for (const auto& item : conll2000_items(sentence)) {
        out += crf::format_crfsuite_item(item.label, item.attributes());
        out += '\n';
      }
      out += '\n';
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    });
  } catch (const crf::DataFormatError& e) {
    throw InputError(e.what());
  }
  return kExitOk;
}

constexpr const char* kParameterHelp =
    "trainer option name=value, repeatable (CRFsuite names): c1 (L1, switches to OWL-QN), c2 (L2, default 1; "
    "objective = NLL + c2*|w|^2), num_memories (6), max_iterations (0 = none), period (10), delta (1e-5: stop when "
    "(f[k-period]-f[k])/f[k] < delta), epsilon (1e-5), max_linesearch (20), feature.possible_states (0: only "
    "attribute/label pairs seen in training), feature.possible_transitions (1), feature.start_end (1), "
    "algorithm (lbfgs, the default and the faster on every corpus measured; newton: trust-region Newton, L2 only), "
    "for newton cg_tolerance (0.1) and preconditioner (cholmod | none)";

const CommandRegistration registration(30, [](CLI::App& app, int& exit_code) {

  auto train_args = std::make_shared<TrainArguments>();
  auto* train = app.add_subcommand(
      "train", "Train a linear-chain CRF (L-BFGS with L2 by default) and save it as a CrfModel record file; "
               "progress (iteration, objective, improvement, seconds) goes to stderr");
  add_data_arguments(train, train_args->data);
  train->add_option("-o,--output", train_args->output, "model file to write")
      ->required()
      ->check(pipelines::output_folder_exists("-o"));
  train->add_option("-p,--parameter", train_args->parameters, kParameterHelp);
  train->add_option("--threads", train_args->threads,
                    "threads for the gradient (the model is the same bytes for any thread count)")
      ->check(pipelines::flag_check(pipelines::stage_parameter("train", "threads"), "--threads"))
      ->capture_default_str();
  train->add_option("--resume", train_args->resume,
                    "start from this model's weights (features it shares by attribute and label name)");
  on_run(train, exit_code, [train_args] { return run_train(*train_args); });

  auto tag_args = std::make_shared<TagArguments>();
  auto* tag = app.add_subcommand(
      "tag", "Label sequences with a trained model (Viterbi): one label a line, a blank line after each sequence");
  add_data_arguments(tag, tag_args->data);
  tag->add_option("-m,--model", tag_args->model, "model file (from explica train)")->required();
  tag->add_flag("-t,--evaluate", tag_args->evaluate,
                "compare with the labels in the data: accuracy, per-label precision/recall/F1, conlleval chunk F1");
  tag->add_flag("-q,--quiet", tag_args->quiet, "do not print the labels");
  on_run(tag, exit_code, [tag_args] { return run_tag(*tag_args); });

  auto cv_args = std::make_shared<CvArguments>();
  auto* cv = app.add_subcommand(
      "cv", "k-fold cross-validation grouped by group_id (records) or by sequence (crfsuite text): per-fold and "
            "mean ± sd token accuracy, per-label precision/recall/F1 and chunk F1");
  add_data_arguments(cv, cv_args->data);
  cv->add_option("-k,--folds", cv_args->folds, "number of folds")
      ->check(pipelines::flag_check(pipelines::integer_parameter("folds", 2, 1000, "5", "folds"), "--folds"))
      ->capture_default_str();
  cv->add_option("--seed", cv_args->seed, "seed of the group-to-fold assignment")
      ->check(pipelines::flag_check(pipelines::seed_parameter(), "--seed"))
      ->capture_default_str();
  cv->add_option("-p,--parameter", cv_args->parameters, kParameterHelp);
  cv->add_option("--threads", cv_args->threads, "threads for the gradient")
      ->check(pipelines::flag_check(pipelines::stage_parameter("train", "threads"), "--threads"));
  on_run(cv, exit_code, [cv_args] { return run_cv(*cv_args); });

  auto* crf_group = app.add_subcommand("crf", "CRF model and data utilities (dump, conll2000)");
  crf_group->require_subcommand(1);
  auto model_path = std::make_shared<std::string>();
  auto* dump = crf_group->add_subcommand(
      "dump", "Print a model as text: labels, training options, transitions, non-zero state features");
  dump->add_option("MODEL", *model_path, "model file")->required();
  on_run(dump, exit_code, [model_path] { return run_dump(*model_path); });
  auto conll_path = std::make_shared<std::string>();
  auto* conll = crf_group->add_subcommand(
      "conll2000", "Print a CoNLL-2000 chunking file (word POS chunk) as CRFsuite text with the 19 standard templates");
  conll->add_option("FILE", *conll_path, "CoNLL-2000 file")->required();
  on_run(conll, exit_code, [conll_path] { return run_conll2000(*conll_path); });
});

}  // namespace
}  // namespace explica::cli
