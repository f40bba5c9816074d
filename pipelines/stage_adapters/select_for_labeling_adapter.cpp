// The select_for_labeling stage's adapter: a simulated labeling study (stages/select_for_labeling.hpp)
// from a labeled pool and a test set, uncertainty order against random order; writes one
// LabelBudgetPoint per round, which the label_budget report reads.
#include <fmt/core.h>

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/select_for_labeling.hpp"

namespace explica::pipelines {
namespace {

stages::LabelBudgetParameters read_parameters(StageParameters& p) {
  stages::LabelBudgetParameters s;
  try {
    for (const auto& spec : trainer_parameters())
      if (p.has(spec.name)) crf::set_trainer_option(s.trainer, spec.name, p.get<std::string>(spec.name));
    s.strategies = comma_list(p.get<std::string>("strategies"));
    s.measure = stages::parse_uncertainty_measure(p.get<std::string>("measure"));
    s.density_beta = p.get<double>("density");
    s.density_reference = p.get<std::size_t>("density_reference");
    s.seed_plans = p.get<std::uint32_t>("seed_plans");
    s.batch = p.get<std::uint32_t>("batch");
    s.max_rounds = p.get<std::uint32_t>("max_rounds");
    s.repetitions = p.get<std::uint32_t>("repetitions");
    s.seed = p.get<std::uint64_t>("seed");
    s.labels_from_annotator = p.get<std::string>("labels") == "annotator";
    s.templates = stages::FeatureTemplates::parse(p.get<std::string>("templates"));
    s.scheme = stages::parse_label_scheme(p.get<std::string>("label_scheme"));
    s.explicability = p.get<std::string>("explicability");
    s.predictability = p.get<std::string>("predictability");
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(std::string("stage select_for_labeling: ") + e.what());
  }
  s.threads = p.get<unsigned>("threads");
  return s;
}

}  // namespace

StageKind select_for_labeling_stage_kind() {
  StageKind k;
  k.name = "select_for_labeling";
  k.version = 1;
  k.summary = "a simulated labeling study: rounds of train -> label the k plans the model is least sure of (or k "
              "random ones) -> retrain; writes LabelBudgetPoint records (error and accuracy per labeled actions)";
  k.inputs = {{"pool", "LabeledPlan"}, {"test", "LabeledPlan"}};
  k.output_type = "LabelBudgetPoint";
  k.sharding = StageSharding::whole();  // rounds of train-pick-label over the whole pool, repetitions inside
  k.parameters_help =
      "    pool: plans labeled by a simulated panel (label stage, labeler=panel); each plan's labels are revealed\n"
      "    only when it is chosen, one annotator's (labels=annotator) or the record's own (labels=record).\n"
      "    test: held-out labeled plans; the error is |θ_CRF − θ*|, |β_CRF − β*| against the panel's mean.\n"
      "    Per repetition: the same seed set and labels for every strategy, and one model on the whole pool\n"
      "    (strategy \"all\", the report's reference).  Uncertainty: stages/label_uncertainty.hpp, the ranking\n"
      "    `explica serve --order uncertainty` uses.";
  k.parameters = {
      choice_list_parameter("strategies", {}, {"uncertainty", "random"}, "uncertainty,random", "the orders compared"),
      choice_parameter("measure", stages::uncertainty_measure_names(), "entropy",
                       "uncertainty's φ: token entropy of the marginals, least confidence of the Viterbi path, margin "
                       "of the two best paths"),
      real_parameter("density", 0, 100, "1", "density weight exponent β (Settles & Craven 2008); 0: uncertainty alone"),
      integer_parameter("density_reference", 1, 1000000, "500", "at most this many pool plans to compare each plan with for its density"),
      integer_parameter("seed_plans", 1, 1000000, "5", "plans labeled before the first model (a random seed set)"),
      integer_parameter("batch", 1, 1000000, "5", "plans added per round"),
      integer_parameter("max_rounds", 0, 1000000, "0", "rounds measured per strategy (0: until the pool is exhausted)"),
      integer_parameter("repetitions", 1, stages::kMaxLabelBudgetRepetitions, "5",
                        "repetitions (seed sets, annotator draws, random orders): the report pairs strategies over them"),
      seed_parameter("1", "seed of the seed sets, random orders and annotator draws"),
      choice_parameter("labels", {"annotator", "record"}, "annotator",
                       "what a chosen plan reveals: one panel annotator's labels (drawn per plan) or the record's labels"),
      choice_list_parameter("templates", {"paper", "ours"},
                            {"action", "action_args", "state", "added", "deleted", "lifted", "goal_progress",
                             "optimal_progress", "targets"},
                            "paper", "the feature templates of every model"),
      choice_parameter("label_scheme", {"pair", "current"}, "pair", "pair (current>next) or current"),
      choice_parameter("explicability", stages::measures::explicability_measure_names(), "eq6", "the measure F_θ"),
      choice_parameter("predictability", stages::measures::predictability_measure_names(), "eq7", "the measure F_β"),
      threads_parameter("0", "parallel jobs, one per repetition and strategy (0 = one per core; the same bytes for any count)",
                        true),
  };
  for (auto spec : trainer_parameters()) k.parameters.push_back(std::move(spec));
  k.check_combination = [](const formats::Json& values) {
    StageParameters p("select_for_labeling", values);
    read_parameters(p);
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    const stages::LabelBudgetParameters s = read_parameters(p);
    p.finish();
    auto pool = open_source<formats::LabeledPlan>(run.input("pool"));
    auto test = open_source<formats::LabeledPlan>(run.input("test"));
    std::vector<stages::LabelBudgetPoint> points;
    try {
      points = stages::simulate_label_budget(*pool, *test, s);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("stage select_for_labeling: ") + e.what());
    }
    auto sink = open_sink<stages::LabelBudgetPoint>(run.output, run.header_parameters);
    for (const auto& point : points) {
      sink->put(point);
      if (point.strategy == "all" || point.chosen.empty())
        fmt::print(stderr, "[select_for_labeling] repetition {} {:<11} {:>4} plans {:>6} actions  |θ err| {:.3f}  accuracy {:.3f}\n",
                   point.repetition, point.strategy, point.labeled_plans, point.labeled_actions, point.theta_error,
                   point.accuracy);
    }
    sink->close();
  };
  return k;
}

}  // namespace explica::pipelines
