// Planning and scoring from Python, on the code paths of the `explica` commands:
//   load_task / parse_task     planner::load_task (explica plan's reader: file:line errors)
//   plan                       planner::solve_task (explica plan) for the planner's searches
//                              (planner/search/registry.hpp); stages::synthesize_plan (the
//                              synthesize stage) for ff-expd (stages/search_catalog.hpp)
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
#include "pipelines/python/python_json.hpp"
#include "pipelines/runner/pipeline_runner.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "planner/plan_file.hpp"
#include "planner/planner.hpp"
#include "planner/search/registry.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/search_catalog.hpp"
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

std::vector<std::string> plan_steps(const py::object& plan) {
  if (py::isinstance<py::str>(plan) || py::hasattr(plan, "__fspath__")) {
    const std::string path = py::str(plan);
    try {
      return planner::read_plan_file(path);
    } catch (const std::runtime_error& e) {
      throw cli::InputError(e.what());
    }
  }
  return plan.cast<std::vector<std::string>>();
}

py::dict statistics_dict(const planner::SearchCounters& c) {
  py::dict s;
  s["wall_seconds"] = c.wall_seconds;
  s["expansions"] = c.expansions;
  s["evaluations"] = c.evaluations;
  s["generated"] = c.generated;
  return s;
}

py::dict plan(const PyTask& t, const std::string& search, const std::string& heuristic, const py::object& time_limit,
              const py::object& memory_limit, const py::object& max_expansions, const py::object& max_evaluations,
              const py::object& model, const std::string& mode, double alpha,
              const std::optional<std::vector<std::string>>& public_goal) {
  planner::SearchLimits limits;
  limits.time_seconds = checked_limit<double>(time_limit, "time_limit");
  limits.memory_mb = checked_limit<std::size_t>(memory_limit, "memory_mb");
  limits.max_expansions = checked_limit<std::uint64_t>(max_expansions, "max_expansions");
  limits.max_evaluations = checked_limit<std::uint64_t>(max_evaluations, "max_evaluations");
  py::dict out;
  const stages::SearchChoice* choice = stages::find_search_choice(search);
  if (choice && choice->needs_model) {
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

py::dict validate(const PyTask& t, const py::object& plan) {
  const auto steps = plan_steps(plan);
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
std::vector<std::string> label_set(const py::handle& value) {
  if (value.is_none()) return {};
  if (py::isinstance<py::str>(value)) {
    const auto s = value.cast<std::string>();
    return s.empty() ? std::vector<std::string>{} : std::vector<std::string>{s};
  }
  return value.cast<std::vector<std::string>>();
}

std::vector<formats::StepLabel> step_labels(const py::iterable& labels) {
  std::vector<formats::StepLabel> out;
  for (const auto& l : labels) {
    formats::StepLabel s;
    if (py::isinstance<py::dict>(l)) {
      const auto d = l.cast<py::dict>();
      if (d.contains("current")) s.current = label_set(d["current"]);
      if (d.contains("next")) s.next = label_set(d["next"]);
    } else {
      const auto pair = l.cast<py::sequence>();
      if (pair.size() != 2) throw py::value_error("a label is {'current': ..., 'next': ...} or a (current, next) pair");
      s.current = label_set(pair[0]);
      s.next = label_set(pair[1]);
    }
    out.push_back(std::move(s));
  }
  return out;
}

py::dict score(const PyTask& t, const py::object& plan, const py::object& model,
               const std::optional<std::vector<std::string>>& public_goal) {
  const auto steps = plan_steps(plan);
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

void run_stage(const std::string& kind, const std::map<std::string, std::string>& inputs, const std::string& output,
               const py::object& parameters) {
  formats::Json given = parameters.is_none() ? formats::Json::object() : from_python(parameters, "parameters");
  if (!given.is_object()) throw py::value_error("parameters must be a dict");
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
  m.def("load_task", [](const py::object& domain, const py::object& problem, std::size_t memory_limit) {
          return load_task(py::str(domain), py::str(problem), memory_limit);
        },
        py::arg("domain"), py::arg("problem"), py::arg("memory_limit") = 0,
        "Reads and grounds a PDDL domain and problem file as `explica plan` does; a PDDL error raises PddlError "
        "with FILE:LINE:COLUMN; grounding past memory_limit MB (0: the CLI's default) raises LimitError.");
  m.def("parse_task",
        [](std::string domain_text, std::string problem_text, std::string domain_name, std::string problem_name,
           std::size_t memory_limit) {
          return parse_task(std::move(domain_text), std::move(domain_name), std::move(problem_text),
                            std::move(problem_name), memory_limit);
        },
        py::arg("domain_text"), py::arg("problem_text"), py::arg("domain_name") = "domain.pddl",
        py::arg("problem_name") = "problem.pddl", py::arg("memory_limit") = 0,
        "The same from PDDL texts; the names are what error messages call the texts.");
  // The search names come from the one list (stages/search_catalog.hpp); pybind11 keeps the pointer.
  static const std::string plan_doc =
      "Plans the task: search " + planner::spelled_list(planner::search_names()) +
      " (explica plan's planner, heuristic " + planner::spelled_list(planner::heuristic_names()) +
      "), or ff-expd with model=PATH (the synthesize stage: FF with the CRF's predicted inexplicable actions, mode "
      "theta|beta|both, weight alpha, public_goal the human's G, default the task's goal).  Returns planner, status "
      "(solved, unsolvable, limit), actions, cost and statistics.";
  m.def("plan", &plan, py::arg("task"), py::arg("search") = "ff", py::arg("heuristic") = "",
        py::arg("time_limit") = 0, py::arg("memory_limit") = 0, py::arg("max_expansions") = 0,
        py::arg("max_evaluations") = 0, py::arg("model") = py::none(), py::arg("mode") = "theta",
        py::arg("alpha") = 1.0, py::arg("public_goal") = py::none(), plan_doc.c_str());
  m.def("validate", &validate, py::arg("task"), py::arg("plan"),
        "Checks a plan (a list of steps \"(action args)\" or a plan file path) as `explica validate` does: valid, "
        "reason, failing_step, failing_action, failed_precondition, unmet_goals, cost.");
  m.def("score", &score, py::arg("task"), py::arg("plan"), py::arg("model"), py::arg("public_goal") = py::none(),
        "Labels one plan with a CRF model file and computes θ and β, as `explica score --json`: plan_id, labels "
        "(current and next per action, entry 0 for a_0), theta, beta.  An invalid plan raises InputError.");
  m.def("theta", [](const py::iterable& labels, const std::string& measure) {
          return (*stages::measures::make_explicability_measure(measure))(step_labels(labels));
        },
        py::arg("labels"), py::arg("measure") = "eq6", "Explicability θ of a label sequence (entry 0 for a_0)");
  m.def("beta", [](const py::iterable& labels, const std::string& measure) {
          return (*stages::measures::make_predictability_measure(measure))(step_labels(labels));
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
