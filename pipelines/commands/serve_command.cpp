// explica serve: the labeling page (pipelines/serve/).  People watch plans unfold action by
// action and give, at each action, the current task and the next expected one, as the paper's
// subjects did; the labels land in a JSON Lines file `explica labels import` reads.
#include <fmt/core.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>

#include "formats/record_file_stream.hpp"
#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/dds/termination_signals.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/serve/http_server.hpp"
#include "pipelines/serve/labeling_service.hpp"
#include "pipelines/serve/plan_order.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/label_uncertainty.hpp"
#include "stages/task_set.hpp"

namespace explica::cli {
namespace {

struct ServeArguments {
  std::string plans, labels, listen = "127.0.0.1", tasks, view = "auto", model;
  int port = 8080;
  // --order and what it reads (pipelines/serve/plan_order.hpp); `given` names the order flags
  // set on the command line, which the file order refuses.
  std::string order = "file", uncertainty = "entropy";
  double density = 1, retrain_seconds = 300;
  unsigned overlap = 1, retrain_every = 5;
  std::uint64_t seed = 1;
  std::vector<std::string> given;
};

// The trainer options a model file records, for retraining it (--order uncertainty): the
// regularization and feature set it was trained with; the rest keeps crf's defaults.
crf::TrainerOptions trainer_options_of(const std::vector<formats::KeyValue>& training) {
  crf::TrainerOptions options;
  for (const auto& kv : training)
    if (kv.key == "c1" || kv.key == "c2" || kv.key == "feature.possible_states" ||
        kv.key == "feature.possible_transitions" || kv.key == "feature.start_end") {
      try {
        crf::set_trainer_option(options, kv.key, kv.value);
      } catch (const std::invalid_argument&) {
        // A value this build does not read: its default, as `explica train` would start.
      }
    }
  return options;
}

pipelines::serve::OrderOptions order_options(const ServeArguments& a, const pipelines::ModelInput* model) {
  pipelines::serve::OrderOptions o;
  o.kind = pipelines::serve::parse_order_kind(a.order);
  if (o.kind == pipelines::serve::OrderKind::file && !a.given.empty())
    throw InputError(a.given.front() + " applies to --order uncertainty or random, not to the file order");
  if (o.kind == pipelines::serve::OrderKind::uncertainty && !model)
    throw InputError("--order uncertainty needs --model: the model whose uncertainty chooses the plans (it is retrained "
                     "from the labels as they come)");
  o.measure = stages::parse_uncertainty_measure(a.uncertainty);
  o.density_beta = a.density;
  o.overlap = a.overlap;
  o.retrain_every = a.retrain_every;
  o.retrain_seconds = a.retrain_seconds;
  o.seed = a.seed;
  if (model) o.trainer = trainer_options_of(model->training);
  return o;
}

std::vector<std::string> split_tasks(const std::string& text) {
  std::vector<std::string> tasks;
  std::stringstream in(text);
  for (std::string t; std::getline(in, t, ',');)
    if (!t.empty()) tasks.push_back(t);
  return tasks;
}

int serve(const ServeArguments& a) {
  if (a.view != "auto" && a.view != "generic") throw InputError("--view: auto or generic, got '" + a.view + "'");
  std::vector<formats::Plan> plans;
  {
    formats::RecordFileSource<formats::Plan> source(a.plans);
    formats::Plan plan;
    while (source.next(plan)) plans.push_back(std::move(plan));
  }
  pipelines::serve::ServiceOptions options;
  options.labels = a.labels;
  // --tasks FILE (a tasks file, stages/task_set.hpp) or a comma list of names.
  if (!a.tasks.empty() && std::filesystem::is_regular_file(a.tasks)) {
    const auto set = stages::parse_task_set(pipelines::read_tasks_file(a.tasks), a.tasks);
    options.tasks = set.names;
    options.label_sets = set.sets;
  } else {
    options.tasks = split_tasks(a.tasks);
  }
  options.view = a.view == "generic" ? pipelines::serve::ViewKind::generic : pipelines::serve::ViewKind::automatic;
  if (!a.model.empty()) {
    pipelines::ModelInput m = pipelines::load_model_file(a.model);
    options.order = order_options(a, &m);
    options.model = std::make_shared<const crf::Model>(std::move(m.model));
    options.templates = m.templates;
    options.scheme = m.scheme;
  } else {
    options.order = order_options(a, nullptr);
  }
  std::unique_ptr<pipelines::serve::LabelingService> service;
  try {
    service = std::make_unique<pipelines::serve::LabelingService>(std::move(plans), options);
  } catch (const std::invalid_argument& e) {
    throw InputError(a.plans + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  for (const auto& warning : service->warnings()) fmt::print(stderr, "warning: {}\n", warning);
  pipelines::serve::LabelServer server(*service);
  int port = 0;
  try {
    port = server.bind(a.listen, a.port);
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("--listen/--port: ") + e.what());
  }
  dds::TerminationSignalScope signals;
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done && !dds::termination_signal()) std::this_thread::sleep_for(dds::kPollInterval);
    server.stop();
  });
  // Tests and scripts read the port from this line (with --port 0 it is the one the system chose).
  fmt::print(stderr, "explica serve: http://{}:{}/ ({} plans; labels to {}, journal {})\n",
             a.listen.find(':') != std::string::npos ? "[" + a.listen + "]" : a.listen, port, service->plan_count(),
             a.labels, pipelines::serve::journal_path_for(a.labels).string());
  if (options.order.kind != pipelines::serve::OrderKind::file)
    fmt::print(stderr, "explica serve: order {}, each plan to at most {} annotator(s){}\n", a.order, a.overlap,
               options.order.kind == pipelines::serve::OrderKind::uncertainty
                   ? fmt::format("; {} x density^{}, retrained every {} finished plans / {} s", a.uncertainty, a.density,
                                 a.retrain_every, a.retrain_seconds)
                   : fmt::format("; seed {}", a.seed));
  std::fflush(stderr);
  server.run();
  done = true;
  watcher.join();
  return kExitOk;
}

const CommandRegistration registration(37, [](CLI::App& app, int& exit_code) {
  auto a = std::make_shared<ServeArguments>();
  auto* cmd = app.add_subcommand(
      "serve",
      "Serve a web page where people label plans step by step (current task and next expected task at each "
      "action), saving every label as it is given: LABELS gets one JSON Lines line per finished plan, the format "
      "`explica labels import` reads; LABELS.journal holds every label, fsynced before it is acknowledged");
  cmd->add_option("--plans", a->plans, "record file of Plan records to label (unsolved plans are left out)")
      ->required();
  cmd->add_option("--labels", a->labels,
                  "label file to append finished plans to (JSON Lines; created when missing; the first annotator "
                  "to finish a plan writes its line, every annotator's labels stay in LABELS.journal)")
      ->required()
      ->check(pipelines::output_folder_exists("--labels"));
  cmd->add_option("--port", a->port, "TCP port (default 8080; 0: any free port, printed on stderr)")
      ->check(pipelines::flag_check(pipelines::integer_parameter("port", 0, 65535, "8080", "TCP port"), "--port"));
  cmd->add_option("--listen", a->listen,
                  "address to bind (default 127.0.0.1: this machine only; 0.0.0.0 for every interface — plain "
                  "HTTP, so only on a network you trust)");
  cmd->add_option("--tasks", a->tasks,
                  "a tasks file (docs/own-domain.md) or task names, comma-separated, replacing the plans' own task "
                  "sets (default: rover and heavy-blocks theirs, any other plan its declared task set, else one "
                  "task per goal predicate)");
  cmd->add_option("--model", a->model,
                  "CRF model file (a pipeline's model.rec): the explanation shown once a plan is finished gets the "
                  "model's labels, their probabilities and θ, β (without it: the causal links only)");
  cmd->add_option("--view", a->view, "auto (default: rover grid, blocks towers, else atoms) or generic (always atoms)");
  cmd->add_option("--order", a->order,
                  "file (default: every annotator labels every plan, in the plan file's order), uncertainty (the plan "
                  "the model is least sure of next; needs --model, retrained in the background from the labels so "
                  "far) or random (a seeded random order); the last two give each plan to at most --overlap "
                  "annotators and journal why each plan was chosen (docs/labeling.md)")
      ->check(CLI::IsMember({"file", "uncertainty", "random"}));
  // The order's own flags; given with --order file they are refused (order_options).
  auto order_flag = [cmd, a](CLI::Option* option) {
    option->each([a, name = option->get_name()](const std::string&) { a->given.push_back(name); });
    return option;
  };
  order_flag(cmd->add_option("--uncertainty", a->uncertainty,
                             "with --order uncertainty: entropy (default: token entropy of the marginals), "
                             "least_confidence (of the Viterbi path) or margin (of the two best paths)"))
      ->check(CLI::IsMember(stages::uncertainty_measure_names()));
  order_flag(cmd->add_option("--density-weight", a->density,
                             "with --order uncertainty: exponent β of the density weight (default 1; 0: uncertainty "
                             "alone), so plans unlike all others are not picked first"))
      ->check(pipelines::flag_check(pipelines::real_parameter("density", 0, 100, "1", "density weight"), "--density-weight"));
  order_flag(cmd->add_option("--overlap", a->overlap,
                             "with --order uncertainty|random: annotators each plan is given to (default 1: nobody "
                             "gets a plan another has; 2 or more to measure agreement)"))
      ->check(pipelines::flag_check(pipelines::integer_parameter("overlap", 1, 1000, "1", "overlap"), "--overlap"));
  order_flag(cmd->add_option("--retrain-every", a->retrain_every,
                             "with --order uncertainty: retrain after this many finished plans (default 5; 0: not by count)"))
      ->check(pipelines::flag_check(pipelines::integer_parameter("retrain_every", 0, 1000000, "5", "plans"), "--retrain-every"));
  order_flag(cmd->add_option("--retrain-seconds", a->retrain_seconds,
                             "with --order uncertainty: retrain this long after the last training when labels came "
                             "since (default 300; 0: not by time)"))
      ->check(pipelines::flag_check(pipelines::real_parameter("retrain_seconds", 0, 1e7, "300", "seconds"), "--retrain-seconds"));
  order_flag(cmd->add_option("--seed", a->seed, "with --order random: the order's seed (default 1)"))
      ->check(pipelines::flag_check(pipelines::seed_parameter(), "--seed"));
  on_run(cmd, exit_code, [a] { return serve(*a); });
});

}  // namespace
}  // namespace explica::cli
