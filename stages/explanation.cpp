// The explanation of a plan: causal links and the CRF's labels with their marginals
// (explanation.hpp has the format and the decisions).
#include "stages/explanation.hpp"

#include <fmt/core.h>

#include <algorithm>

#include "planner/causal_links.hpp"
#include "planner/validator.hpp"
#include "stages/featurize.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/score.hpp"

namespace explica::stages {
namespace {

constexpr double kInexplicableProbability = 0.5;

std::string set_text(const std::vector<std::string>& set) {
  if (set.empty()) return "∅";
  std::string t;
  for (const auto& x : set) t += (t.empty() ? "" : "+") + x;
  return t;
}

}  // namespace

PlanPrediction predict_plan(const planner::Task& task, const std::vector<std::string>& actions,
                            const std::vector<std::string>& public_goal, const ExplanationModel& model) {
  const auto theta = measures::make_explicability_measure(model.explicability);
  const auto beta = measures::make_predictability_measure(model.predictability);
  formats::LabeledPlan plan;
  plan.plan.actions = actions;
  plan.plan.problem.public_goal = public_goal;
  const formats::FeatureSequence sequence = featurize_plan(plan, task, FeaturizeParameters{model.templates, model.scheme});
  const crf::Model& crf = *model.model;
  const crf::EncodedSequence encoded = encode_items(crf, sequence.items);
  const std::vector<std::uint32_t> y = crf.tag(encoded);
  const std::vector<double> marginals = crf.marginals(encoded);
  const std::uint32_t L = crf.label_count();
  std::vector<formats::StepLabel> decoded(L);
  for (std::uint32_t j = 0; j < L; ++j) decoded[j] = decode_step_label(crf.label_name(j), model.scheme);

  PlanPrediction p;
  const std::size_t T = y.size();
  p.current_probability.assign(T, 0);
  p.next_probability.assign(T, 0);
  p.empty_probability.assign(T, 0);
  for (std::size_t t = 0; t < T; ++t) {
    p.labels.push_back(decoded[y[t]]);
    const formats::StepLabel& chosen = decoded[y[t]];
    for (std::uint32_t j = 0; j < L; ++j) {
      const double m = marginals[t * L + j];
      if (decoded[j].current == chosen.current) p.current_probability[t] += m;
      if (model.scheme == LabelScheme::Pair && decoded[j].next == chosen.next) p.next_probability[t] += m;
      if (decoded[j].current.empty()) p.empty_probability[t] += m;
    }
  }
  p.theta = (*theta)(p.labels);
  p.beta = (*beta)(p.labels);
  return p;
}

std::vector<std::string> public_goal_atoms(const planner::Task& task, const std::vector<std::string>& atoms) {
  std::vector<std::string> goal;
  for (planner::FactId f : task.goal().facts) goal.push_back(task.fact_name(f));
  if (atoms.empty()) return goal;
  std::vector<std::string> out;
  for (const auto& atom : atoms) {
    const auto f = task.find_fact(atom);
    const auto& facts = task.goal().facts;
    if (!f || std::find(facts.begin(), facts.end(), *f) == facts.end()) {
      std::string listed;
      for (const auto& g : goal) listed += (listed.empty() ? "" : " ") + g;
      throw std::invalid_argument("public goal atom " + planner::Task::normalize_name(atom) +
                                  " is not a fluent atom of the problem's goal (" + listed + ")");
    }
    const std::string& name = task.fact_name(*f);
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return out;
}

PlanExplanation explain_plan(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                             const std::vector<std::string>& public_goal, const ExplanationModel* model) {
  PlanExplanation e;
  e.steps = plan.size();
  e.cost = planner::plan_cost(task, plan);
  const planner::Goal goal = task.make_goal(public_goal);
  for (planner::FactId f : goal.facts) e.public_goal.push_back(task.fact_name(f));
  const planner::CausalStructure cs = planner::causal_structure(task, plan, goal);
  for (planner::FactId f : cs.goals_from_initial_state) e.goals_from_initial_state.push_back(task.fact_name(f));

  const auto step_number = [](std::size_t index) { return index + 1; };
  e.actions.resize(plan.size());
  for (std::size_t i = 0; i < plan.size(); ++i) {
    ActionExplanation& a = e.actions[i];
    a.step = step_number(i);
    a.action = task.op(plan[i]).name;
    for (std::size_t index : cs.needs[i]) {
      const planner::CausalLink& l = cs.links[index];
      a.needs.push_back({task.fact_name(l.fact),
                         l.producer == planner::CausalLink::kInitialState ? 0 : step_number(l.producer)});
    }
    for (std::size_t index : cs.supports[i]) {
      const planner::CausalLink& l = cs.links[index];
      if (l.consumer == planner::CausalLink::kGoal)
        a.achieves_goal.push_back(task.fact_name(l.fact));
      else
        a.supports.push_back({task.fact_name(l.fact), step_number(l.consumer)});
    }
    for (const planner::GoalSupport& s : cs.goals[i])
      a.serves_goals.push_back({task.fact_name(s.goal), s.distance, step_number(s.via)});
    if (a.serves_goals.empty()) {
      a.inexplicable = true;
      a.why.push_back(e.public_goal.empty() ? "G is empty: no goal atom to support" : "supports no goal atom of G");
    }
  }

  if (model && model->model) {
    e.has_model = true;
    e.templates = model->templates.spec();
    e.label_scheme = model->scheme == LabelScheme::Pair ? "pair" : "current";
    const PlanPrediction p = predict_plan(task, planner::operator_names(task, plan), public_goal, *model);
    e.theta = p.theta;
    e.beta = p.beta;
    if (!p.labels.empty()) {
      e.start_next = p.labels[0].next;
      e.start_next_probability = p.next_probability[0];
    }
    for (std::size_t i = 0; i < plan.size() && i + 1 < p.labels.size(); ++i) {
      ActionExplanation& a = e.actions[i];
      a.labels = p.labels[i + 1];
      a.current_probability = p.current_probability[i + 1];
      a.next_probability = p.next_probability[i + 1];
      a.empty_probability = p.empty_probability[i + 1];
      if (a.labels->current.empty()) {
        a.inexplicable = true;
        a.why.push_back(fmt::format("the model labels it ∅ (probability {:.2f})", a.empty_probability));
      } else if (a.empty_probability >= kInexplicableProbability) {
        a.inexplicable = true;
        a.why.push_back(fmt::format("the model gives ∅ probability {:.2f}", a.empty_probability));
      }
    }
  }
  for (const ActionExplanation& a : e.actions)
    if (a.inexplicable) e.most_likely_inexplicable.push_back(a.step);
  if (e.has_model)
    std::stable_sort(e.most_likely_inexplicable.begin(), e.most_likely_inexplicable.end(),
                     [&](std::size_t x, std::size_t y) {
                       return e.actions[x - 1].empty_probability > e.actions[y - 1].empty_probability;
                     });
  return e;
}

formats::Json explanation_json(const PlanExplanation& e) {
  using formats::Json;
  Json j;
  j["steps"] = e.steps;
  j["cost"] = e.cost;
  j["public_goal"] = e.public_goal;
  j["goals_from_initial_state"] = e.goals_from_initial_state;
  if (e.has_model) {
    j["model"] = {{"templates", e.templates},
                  {"label_scheme", e.label_scheme},
                  {"theta", e.theta},
                  {"beta", e.beta},
                  {"start", {{"next", e.start_next}, {"next_probability", e.start_next_probability}}}};
  } else {
    j["model"] = nullptr;
  }
  Json actions = Json::array();
  for (const ActionExplanation& a : e.actions) {
    Json x;
    x["step"] = a.step;
    x["action"] = a.action;
    x["needs"] = Json::array();
    for (const auto& n : a.needs) x["needs"].push_back({{"fact", n.fact}, {"from", n.from}});
    x["supports"] = Json::array();
    for (const auto& s : a.supports) x["supports"].push_back({{"fact", s.fact}, {"to", s.to}});
    x["achieves_goal"] = a.achieves_goal;
    x["serves_goals"] = Json::array();
    for (const auto& s : a.serves_goals)
      x["serves_goals"].push_back({{"goal", s.goal}, {"distance", s.distance}, {"via", s.via}});
    x["serves_no_goal"] = a.serves_goals.empty();
    if (a.labels) {
      Json l;
      l["current"] = a.labels->current;
      l["current_probability"] = a.current_probability;
      l["empty_probability"] = a.empty_probability;
      if (e.label_scheme == "pair") {
        l["next"] = a.labels->next;
        l["next_probability"] = a.next_probability;
      }
      x["labels"] = l;
    }
    x["inexplicable"] = a.inexplicable;
    x["why"] = a.why;
    actions.push_back(std::move(x));
  }
  j["actions"] = std::move(actions);
  j["most_likely_inexplicable"] = e.most_likely_inexplicable;
  return j;
}

std::string explanation_text(const PlanExplanation& e) {
  std::string out;
  std::size_t width = 0;
  for (const auto& a : e.actions) width = std::max(width, a.action.size());
  const int digits = static_cast<int>(std::to_string(std::max<std::size_t>(e.steps, 1)).size());
  const auto name_of = [&](std::size_t step) { return step == 0 ? std::string("the initial state") : e.actions[step - 1].action; };
  std::string goal;
  for (const auto& g : e.public_goal) goal += (goal.empty() ? "" : " ") + g;
  out += fmt::format("plan: {} actions, cost {}; public goal G: {}\n", e.steps, e.cost, goal.empty() ? "(empty)" : goal);
  if (!e.goals_from_initial_state.empty()) {
    std::string held;
    for (const auto& g : e.goals_from_initial_state) held += " " + g;
    out += fmt::format("true from the start (no action serves them):{}\n", held);
  }
  if (e.has_model)
    out += fmt::format("model: templates {}, labels {}; a_0 (start): next {} ({:.2f})\n", e.templates, e.label_scheme,
                       set_text(e.start_next), e.start_next_probability);
  out += "\n";
  const std::string indent(static_cast<std::size_t>(digits) + 2, ' ');
  for (const auto& a : e.actions) {
    out += fmt::format("{:>{}}  ", a.step, digits);
    if (a.labels) {
      out += fmt::format("{:<{}}  current {} ({:.2f})", a.action, width, set_text(a.labels->current),
                         a.current_probability);
      if (e.label_scheme == "pair") out += fmt::format("  next {} ({:.2f})", set_text(a.labels->next), a.next_probability);
      out += fmt::format("  P(∅) {:.2f}", a.empty_probability);
    } else {
      out += a.action;
    }
    out += "\n";
    std::string needs;
    for (const auto& n : a.needs)
      needs += fmt::format("{}{} from {}", needs.empty() ? "" : "; ", n.fact,
                           n.from == 0 ? std::string("the initial state") : std::to_string(n.from));
    out += fmt::format("{}needs     {}\n", indent, needs.empty() ? "nothing" : needs);
    std::string supports;
    for (const auto& s : a.supports)
      supports += fmt::format("{}{} {} with {}", supports.empty() ? "" : "; ", s.to, name_of(s.to), s.fact);
    for (const auto& g : a.achieves_goal) supports += fmt::format("{}goal {}", supports.empty() ? "" : "; ", g);
    out += fmt::format("{}supports  {}\n", indent, supports.empty() ? "nothing" : supports);
    std::string serves;
    for (const auto& s : a.serves_goals)
      serves += s.distance == 1 ? fmt::format("{}{} (achieves it)", serves.empty() ? "" : "; ", s.goal)
                                : fmt::format("{}{} in {} links (via {})", serves.empty() ? "" : "; ", s.goal,
                                              s.distance, s.via);
    out += fmt::format("{}serves    {}\n", indent, serves.empty() ? "no goal atom of G" : serves);
  }
  out += "\n";
  if (e.most_likely_inexplicable.empty()) {
    out += "likely inexplicable to the watcher: none\n";
  } else {
    out += "likely inexplicable to the watcher (∅), most likely first:\n";
    for (std::size_t step : e.most_likely_inexplicable) {
      const auto& a = e.actions[step - 1];
      std::string why;
      for (const auto& w : a.why) why += (why.empty() ? "" : "; ") + w;
      out += fmt::format("{:>{}}  {:<{}}  {}\n", a.step, digits, a.action, width, why);
    }
  }
  if (e.has_model) out += fmt::format("theta {:.4f}\nbeta  {:.4f}\n", e.theta, e.beta);
  return out;
}

}  // namespace explica::stages
