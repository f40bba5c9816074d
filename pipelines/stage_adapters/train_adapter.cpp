#include <fmt/core.h>

#include "crf/model_file.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/stage_adapters/selection_input.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {

StageKind train_stage_kind() {
  StageKind k;
  k.name = "train";
  k.version = 1;
  k.summary = "train a linear-chain CRF on feature sequences; writes a CrfModel record file";
  k.inputs = {{"sequences", "FeatureSequence"}, {kSelectionRole, "CvResult", true}};
  k.parameters_help = "    selection: a cv step's output; train then uses the chosen candidate's c2 (no c2 parameter)";
  k.output_type = "CrfModel";
  k.sharding = StageSharding::whole();  // one model of every sequence (may depend on threads)
  k.parameters = trainer_parameters();
  k.parameters.push_back(threads_parameter("1", "gradient threads (the same model bytes for any count)", false));
  // Issue 31: a corpus whose model would not fit is refused before the first iteration, with its
  // counts and the setting to change (stages/train.hpp says how the estimate is made).
  k.parameters.push_back(real_parameter("max_minutes", 0, 1e6, "10",
                                        "refuse a corpus whose training is estimated to take longer (0 = no bound; "
                                        "estimated from the label, item and attribute counts, stages/train.hpp)"));
  k.parameters.push_back(real_parameter("max_memory_mb", 0, 1e9, "4096",
                                        "refuse a corpus whose model and tables are estimated to need more (0 = no "
                                        "bound)"));
  k.run = [](StageRun& run) {
    if (!run.output.is_file()) throw cli::InputError("train writes a model file, not a stream");
    auto& p = run.parameters;
    crf::TrainerOptions options;
    try {
      for (const auto& spec : trainer_parameters())
        if (p.has(spec.name)) crf::set_trainer_option(options, spec.name, p.get<std::string>(spec.name));
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("train: ") + e.what());
    }
    options.threads = p.get<unsigned>("threads");
    const stages::TrainBounds bounds{p.get<double>("max_minutes"), p.get<double>("max_memory_mb")};
    p.finish();
    const auto selection = read_selection(run, "train");
    if (selection && p.has("c2"))
      throw cli::InputError("train: c2 is given twice, as a parameter and by the selection input " +
                            run.input(kSelectionRole).to_string() + " (" + selection->candidate + "); drop one");
    if (selection) options.c2 = selection->c2;
    options.on_iteration = [](const crf::TrainingProgress& progress) {
      if (progress.iteration % 10 == 0)
        fmt::print(stderr, "[train] iteration {} objective {:.4f} improvement {:.2e}\n", progress.iteration,
                   progress.objective, progress.improvement);
      return true;
    };
    auto source = open_source<formats::FeatureSequence>(run.input("sequences"));
    stages::TrainResult result;
    try {
      result = stages::train(*source, options, selection ? &selection->templates : nullptr, bounds,
                             [](const stages::TrainingCost& cost) { fmt::print(stderr, "[train] {}\n", cost.describe()); });
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("train: ") + e.what());
    } catch (const stages::TrainingTooLarge& e) {
      throw cli::InputError(std::string("train: ") + e.what());
    }
    auto training = result.report.key_values(options);
    training.insert(training.end(), result.provenance.begin(), result.provenance.end());
    if (selection) training.push_back({"selection", selection->candidate + " (by " + selection->criterion + ")"});
    training.push_back({"run", run.header_parameters});
    crf::save_model(run.output.location, result.model, training);
    fmt::print(stderr, "[train] {} iterations, objective {:.4f} ({}), {} features\n", result.report.iterations,
               result.report.objective, result.report.stop_reason, result.report.features);
  };
  return k;
}

}  // namespace explica::pipelines
