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
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "planner/pddl/model.hpp"
#include "stages/task_set.hpp"

namespace explica::cli {
namespace {

struct ServeArguments {
  std::string plans, labels, listen = "127.0.0.1", tasks, view = "auto", model;
  int port = 8080;
  bool allow_other_domain = false;
  std::size_t max_connections = pipelines::serve::ServerLimits{}.max_connections;
  std::size_t max_per_address = pipelines::serve::ServerLimits{}.max_connections_per_address;
};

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
    options.model = std::make_shared<const crf::Model>(std::move(m.model));
    options.templates = m.templates;
    options.scheme = m.scheme;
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
  on_run(cmd, exit_code, [a] { return serve(*a); });
});

}  // namespace
}  // namespace explica::cli
