// The cv stage's adapter: reads its parameters and one corpus (feature sequences, or labeled
// plans to featurize with each template set of the grid), calls stages::cross_validate_*, writes
// the CvResult records and prints the grid as a table.  How a pipeline consumes the choice: the
// featurize and train stages take the cv step's output as their optional `selection` input
// (selection_input.cpp) — featurize then uses the chosen template set, train the chosen c2.
#include <fmt/core.h>

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/cv.hpp"
#include "stages/measures/label_measures.hpp"

namespace explica::pipelines {
namespace {

stages::CvParameters read_cv_parameters(StageParameters& p) {
  stages::CvParameters s;
  try {
    for (const auto& spec : trainer_parameters())
      if (spec.name != "c2" && p.has(spec.name))
        crf::set_trainer_option(s.trainer, spec.name, p.get<std::string>(spec.name));
    s.folds = p.get<std::uint32_t>("folds");
    s.seed = p.get<std::uint64_t>("seed");
    s.c2_grid = stages::parse_c2_grid(p.get<std::string>("c2_grid"));
    s.templates_grid = stages::parse_templates_grid(p.get<std::string>("templates"));
    s.scheme = stages::parse_label_scheme(p.get<std::string>("label_scheme"));
    s.criterion = p.get<std::string>("criterion");
    stages::check_cv_criterion(s.criterion);
    s.explicability = p.get<std::string>("explicability");
    s.predictability = p.get<std::string>("predictability");
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(std::string("stage cv: ") + e.what());
  }
  s.threads = p.get<unsigned>("threads");
  if (s.c2_grid.size() * s.templates_grid.size() > stages::kMaxCvGrid)
    throw cli::InputError("stage cv: " + std::to_string(s.c2_grid.size() * s.templates_grid.size()) +
                          " candidates (templates x c2_grid); at most " + std::to_string(stages::kMaxCvGrid));
  return s;
}

std::string figure(const formats::MeanSd& m) {
  if (m.mean != m.mean) return "-";
  return fmt::format("{:.3f} ± {:.3f}", m.mean, m.sd);
}

}  // namespace

StageKind cv_stage_kind() {
  StageKind k;
  k.name = "cv";
  k.version = 1;
  k.summary = "k-fold cross-validation of the CRF grouped by source problem, over a grid of template sets x c2; "
              "writes CvResult records, one per candidate, the chosen one selected";
  k.inputs = {{"sequences", "FeatureSequence", true}, {"plans", "LabeledPlan", true}};
  k.output_type = "CvResult";
  k.sharding = StageSharding::whole();  // folds over every sequence
  k.parameters_help =
      "    exactly one input: sequences (one template set; `templates` and `label_scheme` then do not apply)\n"
      "    or plans (featurized with each template set of `templates`).  Folds never split a group_id (a\n"
      "    source problem and its permuted copies).  The choice: best mean by `criterion`; equal means ->\n"
      "    larger c2, then the template set listed first.  featurize and train read it through their\n"
      "    `selection` input.";
  k.parameters = {
      integer_parameter("folds", 2, stages::kMaxCvFolds, "5", "k, the number of folds"),
      seed_parameter("1", "seed of the fold assignment: same seed, same folds"),
      text_parameter("c2_grid", "0.01,0.1,1,10",
                     "the L2 weights to compare, comma-separated (a text: one value via --set is quoted, "
                     "STEP.c2_grid='\"1\"')"),
      text_parameter("templates", "paper",
                     "plans input: template sets to compare, '|'-separated, each as featurize's templates "
                     "(paper|ours|action,state,lifted)"),
      choice_parameter("label_scheme", {"pair", "current"}, "pair", "plans input: pair (current>next) or current"),
      choice_parameter("criterion", {"accuracy", "theta_error", "beta_error"}, "accuracy",
                       "what the choice compares: mean token accuracy (highest) or mean |θ_CRF−θ*|, |β_CRF−β*| (lowest)"),
      choice_parameter("explicability", stages::measures::explicability_measure_names(), "eq6", "the measure F_θ"),
      choice_parameter("predictability", stages::measures::predictability_measure_names(), "eq7", "the measure F_β"),
      threads_parameter("0", "parallel trainings (0 = one per core; the same bytes for any count)", true),
  };
  for (auto spec : trainer_parameters())
    if (spec.name != "c2") k.parameters.push_back(std::move(spec));
  k.check_combination = [](const formats::Json& values) {
    StageParameters p("cv", values);
    read_cv_parameters(p);
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    const bool from_plans = run.inputs.count("plans") != 0;
    if (from_plans == (run.inputs.count("sequences") != 0))
      throw cli::InputError("stage cv needs exactly one input: sequences (FeatureSequence) or plans (LabeledPlan)");
    if (!from_plans && (p.has("templates") || p.has("label_scheme")))
      throw cli::InputError("stage cv: templates and label_scheme apply to the plans input; sequences are featurized already");
    stages::CvParameters s = read_cv_parameters(p);
    p.finish();
    s.on_training = [](std::size_t done, std::size_t total) {
      fmt::print(stderr, "[cv] {}/{} trainings (candidates x folds)\n", done, total);
    };
    std::vector<formats::CvResult> results;
    try {
      if (from_plans) {
        auto source = open_source<formats::LabeledPlan>(run.input("plans"));
        results = stages::cross_validate_plans(*source, s);
      } else {
        auto source = open_source<formats::FeatureSequence>(run.input("sequences"));
        results = stages::cross_validate_sequences(*source, s);
      }
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("stage cv: ") + e.what());
    }
    auto sink = open_sink<formats::CvResult>(run.output, run.header_parameters);
    for (const auto& r : results) {
      sink->put(r);
      fmt::print(stderr, "[cv] {}{:<32} accuracy {}  |θ err| {}  |β err| {}\n", r.selected ? "* " : "  ", r.candidate,
                 figure(r.accuracy), figure(r.theta_error), figure(r.beta_error));
    }
    sink->close();
  };
  return k;
}

}  // namespace explica::pipelines
