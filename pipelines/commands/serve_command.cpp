// explica serve: the labeling page (pipelines/serve/).  People watch plans unfold action by
// action and give, at each action, the current task and the next expected one, as the paper's
// subjects did; the labels land in a JSON Lines file `explica labels import` reads.
#include <fmt/core.h>

#include <algorithm>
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
#include "planner/pddl/model.hpp"
#include "stages/label_uncertainty.hpp"
#include "stages/task_set.hpp"

namespace explica::cli {
namespace {

struct ServeArguments {
  std::string plans, labels, listen = "127.0.0.1", tasks, view = "auto", model;
  int port = 8080;
  bool allow_other_domain = false;
  std::size_t max_connections = pipelines::serve::ServerLimits{}.max_connections;
  std::size_t max_per_address = pipelines::serve::ServerLimits{}.max_connections_per_address;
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

// --tasks FILE checked against the plans' domains (stages::check_task_set: FILE:LINE for an
// unknown predicate, a wrong arity, a $k past the atom's end) and its templates (NAME-$1)
// resolved over the plans' public goals in plan order, so that DELIVER-$1 offers DELIVER-BALL1,
// ... instead of nothing.
std::vector<std::string> tasks_of_file(const stages::TaskSet& parsed, const std::vector<formats::Plan>& plans) {
  std::string checked;
  std::vector<std::string> names = parsed.names;
  for (const auto& plan : plans) {
    if (plan.problem.domain_pddl != checked) {
      try {
        stages::check_task_set(parsed, planner::parse_domain(plan.problem.domain_pddl, plan.problem.problem_id + "/domain.pddl"));
      } catch (const planner::PddlError& e) {
        throw InputError(e.what());
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
      checked = plan.problem.domain_pddl;
    }
    if (parsed.templates.empty()) continue;
    stages::TaskSet resolved = parsed;
    resolved.resolve(plan.problem.public_goal);
    for (const auto& t : resolved.names)
      if (std::find(names.begin(), names.end(), t) == names.end()) names.push_back(t);
  }
  return names;
}

// --tasks: a tasks file or a comma list of task names.  Decided: the value is a file when it
// names something that exists, holds a '/' or ends in ".tasks" — so a path that does not exist is
// "cannot read: No such file or directory", never a task named "/missing/path" — and is read and
// checked as the label stage reads a tasks_file; anything else is a list of names, each checked
// by the tasks file's task-name rule (stages/task_set.hpp: no START, no spaces or commas inside).
stages::TaskSet serve_tasks(const std::string& value) {
  std::error_code ec;
  const bool file = std::filesystem::exists(std::filesystem::symlink_status(value, ec)) ||
                    value.find('/') != std::string::npos ||
                    (value.size() > 6 && value.compare(value.size() - 6, 6, ".tasks") == 0);
  if (file) return stages::parse_task_set(pipelines::read_tasks_file(value), value);
  try {
    return stages::parse_task_names(value, "--tasks");
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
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
  if (!a.tasks.empty()) {
    const auto set = serve_tasks(a.tasks);
    options.tasks = tasks_of_file(set, plans);
    options.label_sets = set.sets;
  }
  options.view = a.view == "generic" ? pipelines::serve::ViewKind::generic : pipelines::serve::ViewKind::automatic;
  if (!a.model.empty()) {
    pipelines::ModelInput m = pipelines::load_model_file(a.model);
    std::string checked;
    for (const auto& plan : plans)
      if (plan.problem.domain_pddl != checked) {
        pipelines::check_model_domain(m, plan.problem.domain_pddl, plan.problem.problem_id + "/domain.pddl",
                                      a.allow_other_domain, "--allow-other-domain");
        checked = plan.problem.domain_pddl;
      }
    options.order = order_options(a, &m);
    options.model = std::make_shared<const crf::Model>(std::move(m.model));
    options.templates = m.templates;
    options.scheme = m.scheme;
  } else {
    options.order = order_options(a, nullptr);
  }
  // The socket first: a port in use or an address not of this machine fails before the label
  // file and its journal are created (the service makes them).
  pipelines::serve::ServerLimits limits;
  limits.max_connections = a.max_connections;
  limits.max_connections_per_address = a.max_per_address;
  pipelines::serve::LabelServer server(limits);
  int port = 0;
  try {
    port = server.bind(a.listen, a.port);
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("--listen/--port: ") + e.what());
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
  server.serve(*service);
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
                  "a tasks file (docs/own-domain.md; a value that exists, holds a '/' or ends in .tasks is one) or "
                  "task names, comma-separated (not START, no spaces), replacing the plans' own task "
                  "sets (default: rover and heavy-blocks theirs, any other plan its declared task set, else one "
                  "task per goal predicate)");
  // The connection limits (pipelines/serve/http_server.hpp's ServerLimits), 1-4096 each.
  auto limit_flag = [cmd](const std::string& flag, std::size_t& value, std::size_t fallback, const std::string& help) {
    cmd->add_option("--" + flag, value, help + " (default " + std::to_string(fallback) + ")")
        ->check(pipelines::flag_check(pipelines::integer_parameter(flag, 1, 4096, std::to_string(fallback), help),
                                      "--" + flag));
  };
  limit_flag("max-connections", a->max_connections, a->max_connections,
             "connections served at once, a thread each; more wait their turn");
  limit_flag("max-connections-per-address", a->max_per_address, a->max_per_address,
             "connections at once from one client address, more are answered 503, so one slow or hostile client "
             "cannot hold every thread");
  cmd->add_option("--model", a->model,
                  "CRF model file (a pipeline's model.rec): the explanation shown once a plan is finished gets the "
                  "model's labels, their probabilities and θ, β (without it: the causal links only)");
  cmd->add_flag("--allow-other-domain", a->allow_other_domain,
                "--model: use a model trained on another domain than the plans' (refused otherwise, exit 2)");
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
