// explica score DOMAIN PROBLEM PLAN --model MODEL: one plan, labeled step by step as in the
// paper's Fig. 2, then its θ and β.
#include <fmt/core.h>


#include "crf/model_file.hpp"
#include "formats/json_view.hpp"
#include "formats/records.hpp"
#include "formats/text_file.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "planner/plan_file.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/domain_identity.hpp"
#include "stages/featurize.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/score.hpp"
#include "stages/train.hpp"

namespace explica::cli {
namespace {

struct ScoreArguments {
  std::string domain, problem, plan, model;
  std::vector<std::string> public_goal;  // atoms; default: the problem's goal
  bool json = false;
  bool allow_other_domain = false;
};

// A PDDL file's text, or an input error with the reason ("is a folder", strerror, too large).
std::string slurp(const std::string& path) {
  try {
    return formats::read_text_file(path, "PDDL file");
  } catch (const formats::TextFileError& e) {
    throw InputError(e.what());
  }
}

std::string set_text(const std::vector<std::string>& set) {
  if (set.empty()) return "∅";
  std::string t;
  for (const auto& x : set) t += (t.empty() ? "" : "+") + x;
  return t;
}

int score(const ScoreArguments& a) {
  const std::string domain_text = slurp(a.domain), problem_text = slurp(a.problem);
  planner::Task task = planner::load_task(domain_text, a.domain, problem_text, a.problem);
  const std::vector<std::string> steps = planner::read_plan_file(a.plan);
  const auto validation = planner::validate_plan(task, steps);
  if (validation.failing_step) {
    fmt::print(stderr, "explica: {}: {}\n", a.plan, validation.reason);
    return kExitNegative;
  }
  const pipelines::ModelInput m = pipelines::load_model_file(a.model);
  pipelines::check_model_domain(m, stages::domain_identity(task.domain(), domain_text), a.allow_other_domain,
                                "--allow-other-domain");
  const auto scored = stages::score_plan(task, steps, a.public_goal, m.model, m.templates, m.scheme, a.plan);
  const auto& labels = scored.labels;
  const double theta = scored.theta, beta = scored.beta;
  if (a.json) {
    formats::Json j;
    j["plan_id"] = a.plan;
    j["labels"] = formats::Json::array();
    for (const auto& l : labels) j["labels"].push_back({{"current", l.current}, {"next", l.next}});
    j["theta"] = theta;
    j["beta"] = beta;
    fmt::print("{}\n", j.dump());
    return kExitOk;
  }
  std::size_t width = 5;
  for (const auto& s : steps) width = std::max(width, s.size());
  fmt::print("{:>4}  {:<{}}  {:<12}  {}\n", "i", "a_i", width, "current", "next");
  for (std::size_t i = 0; i < labels.size(); ++i)
    fmt::print("{:>4}  {:<{}}  {:<12}  {}\n", i, i == 0 ? std::string("(START)") : steps[i - 1], width,
               set_text(labels[i].current), set_text(labels[i].next));
  fmt::print("theta {:.4f}\nbeta  {:.4f}\n", theta, beta);
  return kExitOk;
}

const CommandRegistration registration(45, [](CLI::App& app, int& exit_code) {
  auto a = std::make_shared<ScoreArguments>();
  auto* cmd = app.add_subcommand(
      "score", "Label one plan with a trained model, step by step (current and next task), and print θ and β "
               "(exit 1 if the plan is invalid)");
  cmd->add_option("DOMAIN", a->domain, "domain PDDL")->required();
  cmd->add_option("PROBLEM", a->problem, "problem PDDL")->required();
  cmd->add_option("PLAN", a->plan, "plan file, IPC format")->required();
  cmd->add_option("--model", a->model, "CRF model file (explica train, or a pipeline's model.rec)")->required();
  cmd->add_option("--public-goal", a->public_goal,
                  "the goal the human knows, as atoms \"(stored l3)\" (repeatable; default: the problem's goal)");
  cmd->add_flag("--json", a->json, "one JSON line (plan_id, labels, theta, beta) instead of the table");
  cmd->add_flag("--allow-other-domain", a->allow_other_domain,
                "use a model trained on another domain (refused otherwise, exit 2; for domains that share predicates)");
  on_run(cmd, exit_code, [a] { return score(*a); });
});

}  // namespace
}  // namespace explica::cli
