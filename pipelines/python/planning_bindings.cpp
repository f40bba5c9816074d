// Planning and scoring from Python, on the code paths of the `explica` commands:
//   load_task / parse_task     planner::load_task (explica plan's reader: file:line errors)
//   plan                       planner::solve_task (explica plan) for ff, gbfs, astar;
//                              stages::synthesize_plan (the synthesize stage) for ff-expd
//   validate                   planner::validate_plan (explica validate)
//   score                      stages::score_plan (explica score --json)
//   theta, beta                the measures of stages/measures/label_measures.hpp
//   run_stage                  pipelines::run_single_stage (explica stage): score, solve, ... over files
// Long calls (grounding, search, scoring, a stage) release the GIL.
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formats/records.hpp"
#include "formats/text_file.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/python/bindings.hpp"
#include "pipelines/python/python_arguments.hpp"
#include "pipelines/python/python_json.hpp"
#include "pipelines/runner/pipeline_runner.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "planner/plan_file.hpp"
#include "planner/planner.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/score.hpp"
#include "stages/synthesize.hpp"

namespace explica::python {
namespace {

// A grounded task with the PDDL texts it came from (FF-EXPD plans from a Problem record, which
// carries the texts).
struct PyTask {
  std::string domain_file, problem_file, domain_text, problem_text;
  planner::Task task;
  std::vector<std::string> goal_atoms() const {
    std::vector<std::string> atoms;
    for (const auto f : task.goal().facts) atoms.push_back(task.fact_name(f));
    return atoms;
  }
};

std::shared_ptr<PyTask> parse_task(std::string domain_text, std::string domain_file, std::string problem_text,
                                   std::string problem_file, std::size_t memory_limit_mb) {
  auto t = std::make_shared<PyTask>();
  t->domain_file = std::move(domain_file);
  t->problem_file = std::move(problem_file);
  t->domain_text = std::move(domain_text);
  t->problem_text = std::move(problem_text);
  py::gil_scoped_release release;
  t->task = planner::load_task(t->domain_text, t->domain_file, t->problem_text, t->problem_file,
                               planner::GroundingLimits{memory_limit_mb});
  return t;
}

std::shared_ptr<PyTask> load_task(const std::string& domain, const std::string& problem, std::size_t memory_limit_mb) {
  // The reads of planner::load_task_files: the same messages for a folder, a missing file, a huge one.
  std::string domain_text = formats::read_text_file(domain, "PDDL domain file");
  std::string problem_text = formats::read_text_file(problem, "PDDL problem file");
  return parse_task(std::move(domain_text), domain, std::move(problem_text), problem, memory_limit_mb);
}

// A limit checked by the solve stage's table, the one `explica plan --max-expansions` uses.
template <class T>
T checked_limit(const py::object& value, const std::string& name) {
  const formats::Json json = from_python(value, name);
  if (const auto why = pipelines::stage_parameter("solve", name).problem(json))
    throw cli::InputError("plan(): parameter '" + name + "' = " + json.dump() + ": " + *why);
  return json.get<T>();
}

std::vector<std::string> plan_steps(const py::object& plan, const char* function) {
  const std::string where = argument_name(function, "plan");
  if (py::isinstance<py::str>(plan) || py::hasattr(plan, "__fspath__")) {
    const std::string path = path_argument(plan, where);
    try {
      return planner::read_plan_file(path);
    } catch (const std::runtime_error& e) {
      throw cli::InputError(e.what());
    }
  }
  if (py::isinstance<py::bytes>(plan) || !py::isinstance<py::iterable>(plan))
    wrong_type(where, "a list of action strings or a plan file path", plan);
  std::vector<std::string> steps;
  for (const auto& step : plan) {
    if (!py::isinstance<py::str>(step))
      throw py::type_error(where + " must be a list of action strings or a plan file path, but step " +
                           std::to_string(steps.size()) + " is " + type_name(step));
    steps.push_back(step.cast<std::string>());
  }
  return steps;
}

const PyTask& task_argument(const py::handle& task, const char* function) {
  if (!py::isinstance<PyTask>(task)) wrong_type(argument_name(function, "task"), "an explica.Task (load_task, parse_task)", task);
  return task.cast<const PyTask&>();
}

std::optional<std::vector<std::string>> goal_argument(const py::handle& goal, const char* function) {
  if (goal.is_none()) return std::nullopt;
  return strings_argument(goal, argument_name(function, "public_goal"));
}

py::dict statistics_dict(const planner::SearchCounters& c) {
  py::dict s;
  s["wall_seconds"] = c.wall_seconds;
  s["expansions"] = c.expansions;
  s["evaluations"] = c.evaluations;
  s["generated"] = c.generated;
  return s;
}

py::dict plan(const py::object& task, const py::object& search_object, const py::object& heuristic_object,
              const py::object& time_limit, const py::object& memory_limit, const py::object& max_expansions,
              const py::object& max_evaluations, const py::object& model, const py::object& mode_object,
              const py::object& alpha_object, const py::object& goal_object) {
  const PyTask& t = task_argument(task, "plan");
  const std::string search = text_argument(search_object, argument_name("plan", "search"));
  const std::string heuristic = text_argument(heuristic_object, argument_name("plan", "heuristic"));
  const std::string mode = text_argument(mode_object, argument_name("plan", "mode"));
  const double alpha = number_argument(alpha_object, argument_name("plan", "alpha"));
  const auto public_goal = goal_argument(goal_object, "plan");
  if (!model.is_none()) path_argument(model, argument_name("plan", "model"));
  planner::SearchLimits limits;
  limits.time_seconds = checked_limit<double>(time_limit, "time_limit");
  limits.memory_mb = checked_limit<std::size_t>(memory_limit, "memory_mb");
  limits.max_expansions = checked_limit<std::uint64_t>(max_expansions, "max_expansions");
  limits.max_evaluations = checked_limit<std::uint64_t>(max_evaluations, "max_evaluations");
  py::dict out;
  if (search == "ff-expd") {
    // The synthesize stage's one-problem call, with the parameters its adapter reads.
    if (model.is_none()) throw cli::InputError("plan(search='ff-expd') needs model=PATH (a CrfModel file)");
    if (!heuristic.empty()) throw cli::InputError("plan(search='ff-expd') takes no heuristic (h_FF with the CRF term)");
    const auto m = pipelines::load_model_file(py::str(model));
    stages::SynthesizeParameters s;
    try {
      s.objective.mode = stages::parse_explicability_mode(mode);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("plan(): ") + e.what());
    }
    if (const auto why = pipelines::stage_parameter("synthesize", "alpha").problem(formats::Json(alpha)))
      throw cli::InputError("plan(): parameter 'alpha' = " + formats::Json(alpha).dump() + ": " + *why);
    s.objective.alpha = alpha;
    s.limits = limits;
    s.templates = m.templates;
    s.scheme = m.scheme;
    formats::Problem problem;
    problem.problem_id = t.task.problem_name();
    problem.domain_name = t.task.domain_name();
    problem.domain_pddl = t.domain_text;
    problem.problem_pddl = t.problem_text;
    problem.public_goal = public_goal ? *public_goal : t.goal_atoms();
    formats::Plan p;
    {
      py::gil_scoped_release release;
      try {
        p = stages::synthesize_plan(problem, m.model, s);
      } catch (const std::invalid_argument& e) {
        throw cli::InputError(std::string("plan(): ") + e.what());
      }
    }
    out["planner"] = p.planner;
    out["status"] = p.status;
    out["actions"] = p.actions;
    out["cost"] = p.cost;
    out["statistics"] = to_python(formats::to_json(p.statistics));
    return out;
  }
  if (!model.is_none()) throw cli::InputError("plan(): model= is for search='ff-expd'");
  planner::PlannerConfig config;
  config.search = search;
  config.heuristic = heuristic;
  config.limits = limits;
  planner::SearchResult r;
  {
    py::gil_scoped_release release;
    try {
      r = planner::solve_task(t.task, config);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("plan(): ") + e.what());
    }
  }
  out["planner"] = config.name();
  out["status"] = planner::to_string(r.status);
  out["actions"] = r.status == planner::SearchStatus::solved ? planner::operator_names(t.task, r.plan)
                                                              : std::vector<std::string>{};
  out["cost"] = r.cost;
  out["statistics"] = statistics_dict(r.counters);
  out["initial_h"] = r.initial_h >= planner::kInfiniteCost ? py::object(py::float_(INFINITY)) : py::object(py::int_(r.initial_h));
  out["limit_reached"] = r.limit_reached;
  out["note"] = r.note;
  return out;
}

py::dict validate(const py::object& task, const py::object& plan) {
  const PyTask& t = task_argument(task, "validate");
  const auto steps = plan_steps(plan, "validate");
  planner::PlanValidation v;
  {
    py::gil_scoped_release release;
    v = planner::validate_plan(t.task, steps);
  }
  py::dict out;
  out["valid"] = v.valid;
  out["reason"] = v.reason;
  out["failing_step"] = v.failing_step ? py::object(py::int_(*v.failing_step)) : py::object(py::none());
  out["failing_action"] = v.failing_action;
  out["failed_precondition"] = v.failed_precondition;
  out["unmet_goals"] = v.unmet_goals;
  out["cost"] = v.cost;
  return out;
}

// Labels from Python: a list of {"current": [...], "next": [...]} (a record's StepLabel) or of
// (current, next) pairs, each a task name, '' or None for ∅, or a list of task names.
std::vector<std::string> label_set(const py::handle& value, const std::string& where) {
  if (value.is_none()) return {};
  if (py::isinstance<py::str>(value)) {
    const auto s = value.cast<std::string>();
    return s.empty() ? std::vector<std::string>{} : std::vector<std::string>{s};
  }
  if (!py::isinstance<py::iterable>(value)) wrong_type(where, "a task name, '' or None (the empty set), or a list of task names", value);
  return strings_argument(value, where);
}

std::vector<formats::StepLabel> step_labels(const py::handle& labels, const char* function) {
  const std::string where = argument_name(function, "labels");
  if (py::isinstance<py::str>(labels) || py::isinstance<py::dict>(labels) || !py::isinstance<py::iterable>(labels))
    wrong_type(where, "a list of labels ({'current': ..., 'next': ...} or (current, next) pairs)", labels);
  std::vector<formats::StepLabel> out;
  for (const auto& l : labels) {
    formats::StepLabel s;
    const std::string here = where + "[" + std::to_string(out.size()) + "]";
    if (py::isinstance<py::dict>(l)) {
      const auto d = py::reinterpret_borrow<py::dict>(l);
      if (d.contains("current")) s.current = label_set(d["current"], here + "['current']");
      if (d.contains("next")) s.next = label_set(d["next"], here + "['next']");
    } else {
      if (!py::isinstance<py::sequence>(l) || py::isinstance<py::str>(l) || py::len(l) != 2)
        throw py::type_error(here + " must be {'current': ..., 'next': ...} or a (current, next) pair, not " + type_name(l));
      const auto pair = py::reinterpret_borrow<py::sequence>(l);
      s.current = label_set(pair[0], here + "[0]");
      s.next = label_set(pair[1], here + "[1]");
    }
    out.push_back(std::move(s));
  }
  return out;
}

py::dict score(const py::object& task, const py::object& plan, const py::object& model_object,
               const py::object& goal_object) {
  const PyTask& t = task_argument(task, "score");
  const auto steps = plan_steps(plan, "score");
  const auto model = py::str(path_argument(model_object, argument_name("score", "model")));
  const auto public_goal = goal_argument(goal_object, "score");
  const std::string plan_id = py::isinstance<py::str>(plan) || py::hasattr(plan, "__fspath__") ? std::string(py::str(plan)) : "plan";
  const auto validation = planner::validate_plan(t.task, steps);
  // explica score exits 1 with "PLAN: reason" for a plan that does not apply.
  if (validation.failing_step) throw cli::InputError(plan_id + ": " + validation.reason);
  const auto m = pipelines::load_model_file(py::str(model));
  stages::PlanScore s;
  {
    py::gil_scoped_release release;
    s = stages::score_plan(t.task, steps, public_goal.value_or(std::vector<std::string>{}), m.model, m.templates,
                           m.scheme, plan_id);
  }
  py::dict out;
  out["plan_id"] = plan_id;
  py::list labels;
  for (const auto& l : s.labels) labels.append(to_python(formats::to_json(l)));
  out["labels"] = labels;
  out["theta"] = s.theta;
  out["beta"] = s.beta;
  return out;
}

void run_stage(const py::object& kind_object, const py::object& inputs_object, const py::object& output_object,
               const py::object& parameters) {
  const std::string kind = text_argument(kind_object, argument_name("run_stage", "kind"));
  const std::string output = path_argument(output_object, argument_name("run_stage", "output"));
  std::map<std::string, std::string> inputs;
  for (const auto& [role, file] : dict_argument(inputs_object, argument_name("run_stage", "inputs")))
    inputs[text_argument(role, argument_name("run_stage", "inputs") + " key")] =
        path_argument(file, argument_name("run_stage", "inputs") + " value");
  formats::Json given = parameters.is_none() ? formats::Json::object() : from_python(parameters, "parameters");
  if (!given.is_object()) wrong_type(argument_name("run_stage", "parameters"), "a dict", parameters);
  const nlohmann::json p = given;
  py::gil_scoped_release release;
  pipelines::run_single_stage(kind, inputs, output, p);
}

}  // namespace

void add_planning(py::module_& m) {
  py::class_<PyTask, std::shared_ptr<PyTask>>(m, "Task", "A grounded PDDL task (load_task, parse_task)")
      .def_property_readonly("domain_name", [](const PyTask& t) { return t.task.domain_name(); })
      .def_property_readonly("problem_name", [](const PyTask& t) { return t.task.problem_name(); })
      .def_property_readonly("domain_file", [](const PyTask& t) { return t.domain_file; })
      .def_property_readonly("problem_file", [](const PyTask& t) { return t.problem_file; })
      .def_property_readonly("facts", [](const PyTask& t) { return t.task.num_facts(); })
      .def_property_readonly("operators", [](const PyTask& t) { return t.task.num_operators(); })
      .def_property_readonly("goal", &PyTask::goal_atoms, "the goal's fluent atoms \"(p a b)\"")
      .def_property_readonly("warnings", [](const PyTask& t) { return t.task.warnings(); })
      .def("__repr__", [](const PyTask& t) {
        return "<explica.Task " + t.task.domain_name() + "/" + t.task.problem_name() + ": " +
               std::to_string(t.task.num_facts()) + " facts, " + std::to_string(t.task.num_operators()) + " operators>";
      });
  m.def("load_task", [](const py::object& domain, const py::object& problem, const py::object& memory_limit) {
          return load_task(path_argument(domain, argument_name("load_task", "domain")),
                           path_argument(problem, argument_name("load_task", "problem")),
                           static_cast<std::size_t>(integer_argument(memory_limit, argument_name("load_task", "memory_limit"),
                                                                     0, std::int64_t{1} << 20)));
        },
        py::arg("domain"), py::arg("problem"), py::arg("memory_limit") = 0,
        "Reads and grounds a PDDL domain and problem file as `explica plan` does; a PDDL error raises PddlError "
        "with FILE:LINE:COLUMN; grounding past memory_limit MB (0: the CLI's default) raises LimitError.");
  m.def("parse_task",
        [](const py::object& domain_text, const py::object& problem_text, const py::object& domain_name,
           const py::object& problem_name, const py::object& memory_limit) {
          return parse_task(text_argument(domain_text, argument_name("parse_task", "domain_text")),
                            text_argument(domain_name, argument_name("parse_task", "domain_name")),
                            text_argument(problem_text, argument_name("parse_task", "problem_text")),
                            text_argument(problem_name, argument_name("parse_task", "problem_name")),
                            static_cast<std::size_t>(integer_argument(memory_limit, argument_name("parse_task", "memory_limit"),
                                                                      0, std::int64_t{1} << 20)));
        },
        py::arg("domain_text"), py::arg("problem_text"), py::arg("domain_name") = "domain.pddl",
        py::arg("problem_name") = "problem.pddl", py::arg("memory_limit") = 0,
        "The same from PDDL texts; the names are what error messages call the texts.");
  m.def("plan", &plan, py::arg("task"), py::arg("search") = "ff", py::arg("heuristic") = "",
        py::arg("time_limit") = 0, py::arg("memory_limit") = 0, py::arg("max_expansions") = 0,
        py::arg("max_evaluations") = 0, py::arg("model") = py::none(), py::arg("mode") = "theta",
        py::arg("alpha") = 1.0, py::arg("public_goal") = py::none(),
        "Plans the task: search ff, gbfs or astar (explica plan's planner), or ff-expd with model=PATH (the "
        "synthesize stage: FF with the CRF's predicted inexplicable actions, mode theta|beta|both, weight alpha, "
        "public_goal the human's G, default the task's goal).  Returns planner, status (solved, unsolvable, "
        "limit), actions, cost and statistics.");
  m.def("validate", &validate, py::arg("task"), py::arg("plan"),
        "Checks a plan (a list of steps \"(action args)\" or a plan file path) as `explica validate` does: valid, "
        "reason, failing_step, failing_action, failed_precondition, unmet_goals, cost.");
  m.def("score", &score, py::arg("task"), py::arg("plan"), py::arg("model"), py::arg("public_goal") = py::none(),
        "Labels one plan with a CRF model file and computes θ and β, as `explica score --json`: plan_id, labels "
        "(current and next per action, entry 0 for a_0), theta, beta.  An invalid plan raises InputError.");
  m.def("theta", [](const py::object& labels, const py::object& measure) {
          const auto steps = step_labels(labels, "theta");
          return (*stages::measures::make_explicability_measure(text_argument(measure, argument_name("theta", "measure"))))(steps);
        },
        py::arg("labels"), py::arg("measure") = "eq6", "Explicability θ of a label sequence (entry 0 for a_0)");
  m.def("beta", [](const py::object& labels, const py::object& measure) {
          const auto steps = step_labels(labels, "beta");
          return (*stages::measures::make_predictability_measure(text_argument(measure, argument_name("beta", "measure"))))(steps);
        },
        py::arg("labels"), py::arg("measure") = "eq7", "Predictability β of a label sequence (eq7 or eq7-sets)");
  m.def("run_stage", &run_stage, py::arg("kind"), py::arg("inputs"), py::arg("output"),
        py::arg("parameters") = py::none(),
        "Runs one stage on files as `explica stage KIND --in ROLE=FILE -o OUT -p K=V` does (explica.stages() "
        "lists them); parameters are checked by the stage's table.");
  m.def("stages", [] {
    std::vector<std::string> names;
    for (const auto* k : pipelines::stage_kinds()) names.push_back(k->name);
    return names;
  });
}

}  // namespace explica::python
