#include <fmt/core.h>

#include "crf/model_file.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {

StageKind train_stage_kind() {
  StageKind k;
  k.name = "train";
  k.version = 1;
  k.summary = "train a linear-chain CRF on feature sequences; writes a CrfModel record file";
  k.inputs = {{"sequences", "FeatureSequence"}};
  k.output_type = "CrfModel";
  k.parameters = trainer_parameters();
  k.parameters.push_back(threads_parameter("1", "gradient threads (the same model bytes for any count)", false));
  k.run = [](StageRun& run) {
    if (!run.output.is_file()) throw cli::InputError("train writes a model file, not a stream");
    auto& p = run.parameters;
    crf::TrainerOptions options;
    try {
      for (const auto& spec : trainer_parameters())
        if (p.has(spec.name)) crf::set_trainer_option(options, spec.name, p.get<std::string>(spec.name, ""));
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("train: ") + e.what());
    }
    options.threads = p.get<unsigned>("threads", 1);
    p.finish();
    options.on_iteration = [](const crf::TrainingProgress& progress) {
      if (progress.iteration % 10 == 0)
        fmt::print(stderr, "[train] iteration {} objective {:.4f} improvement {:.2e}\n", progress.iteration,
                   progress.objective, progress.improvement);
      return true;
    };
    auto source = open_source<formats::FeatureSequence>(run.input("sequences"));
    stages::TrainResult result = stages::train(*source, options);
    auto training = result.report.key_values(options);
    training.insert(training.end(), result.provenance.begin(), result.provenance.end());
    training.push_back({"run", run.header_parameters});
    crf::save_model(run.output.location, result.model, training);
    fmt::print(stderr, "[train] {} iterations, objective {:.4f} ({}), {} features\n", result.report.iterations,
               result.report.objective, result.report.stop_reason, result.report.features);
  };
  return k;
}

}  // namespace explica::pipelines
