#pragma once
// Why each action of a plan is there, for a person and for a program: `explica explain` and the
// labeling page of `explica serve` (after an annotator finished a plan) show this one builder's
// output, so the command and the page never disagree.
//
// The causal part (planner/causal_links.hpp, last achievers, for the observer's public goal G):
// per action, the earlier actions (or the initial state) whose effects it needs, the later
// actions it supplies, the goal atoms of G it achieves, and the goal atoms it serves through a
// chain of links (with the chain's length and the action that achieves the atom).  With a CRF
// model: the model's labels of the plan (Viterbi, as the score stage labels plans), each with its
// forward-backward marginal probability, P(current = ∅), and the plan's θ and β from those labels
// (stages/measures/).
//
// JSON (explanation_json), one entry per action a_1 .. a_N in "actions":
//   {"steps": N, "cost": C, "public_goal": ["(at ball1 roomb)", ...],
//    "goals_from_initial_state": [atoms of G true from the start, which no action serves],
//    "model": null | {"templates": "...", "label_scheme": "pair"|"current", "theta": θ, "beta": β,
//                     "start": {"next": [...], "next_probability": p}},      a_0's next label
//    "actions": [{"step": i, "action": "(pick ball1 rooma left)",
//                 "needs": [{"fact": "(at-robby rooma)", "from": k}],        k = 0: the initial state
//                 "supports": [{"fact": "(carry ball1 left)", "to": j}],    j > i, a later action
//                 "achieves_goal": ["(at ball1 roomb)"],                    goal links it produces
//                 "serves_goals": [{"goal": "...", "distance": d, "via": j}],  d links to the goal,
//                                                                            j achieves the atom
//                 "serves_no_goal": true|false,
//                 "labels": absent without a model, else {"current": [...], "current_probability": p,
//                            "empty_probability": P(current = ∅),
//                            "next": [...], "next_probability": p}          (next*: pair scheme only)
//                 "inexplicable": true|false, "why": ["supports no goal atom of G", ...]}],
//    "most_likely_inexplicable": [step numbers, most likely first]}
// Label sets are lists of task names, [] is ∅.
//
// Decisions (the issue leaves them open):
// - An action is reported as likely inexplicable when it serves no goal atom of G (causal), or,
//   with a model, when the model labels it ∅ or gives ∅ a marginal probability of at least 0.5.
//   "most_likely_inexplicable" orders them by P(∅), highest first (without a model: plan order),
//   ties by step.  Both reasons are given when both hold: they are independent evidence.
// - The labels shown are the Viterbi sequence's (the labels θ and β are computed from, as the
//   score stage does), each with the marginal probability of its set (summed over the CRF labels
//   that decode to it: for the pair scheme, P(current = X) sums over every next).  The marginal
//   of a Viterbi label may be below that of another label: the sequence is jointly best.
#include <optional>
#include <string>
#include <vector>

#include "crf/model.hpp"
#include "formats/json_view.hpp"
#include "planner/task.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"

namespace explica::stages {

// A model with what it was trained with (the model file's provenance).
struct ExplanationModel {
  const crf::Model* model = nullptr;  // must outlive the calls
  FeatureTemplates templates;
  LabelScheme scheme = LabelScheme::Pair;
  std::string explicability = "eq6";
  std::string predictability = "eq7";
};

// The model's labels of one plan a_0 .. a_N with their marginals, θ and β.
struct PlanPrediction {
  std::vector<formats::StepLabel> labels;         // Viterbi, entry 0 for a_0
  std::vector<double> current_probability;        // marginal of labels[i].current
  std::vector<double> next_probability;           // marginal of labels[i].next (pair scheme; else 0)
  std::vector<double> empty_probability;          // P(current = ∅)
  double theta = 1, beta = 1;
};

// Featurizes `actions` (a valid plan of `task`) for the public goal G as featurize does and labels
// it.  Throws std::invalid_argument for an unknown measure, PlanStepError for a bad step.
PlanPrediction predict_plan(const planner::Task& task, const std::vector<std::string>& actions,
                            const std::vector<std::string>& public_goal, const ExplanationModel& model);

struct ActionExplanation {
  std::size_t step = 0;  // 1 .. N
  std::string action;
  struct Need {
    std::string fact;
    std::size_t from = 0;  // 0: the initial state, else a step number
  };
  struct Support {
    std::string fact;
    std::size_t to = 0;  // a later step number
  };
  struct Served {
    std::string goal;
    std::size_t distance = 0, via = 0;  // via: a step number
  };
  std::vector<Need> needs;
  std::vector<Support> supports;
  std::vector<std::string> achieves_goal;
  std::vector<Served> serves_goals;
  // With a model:
  std::optional<formats::StepLabel> labels;
  double current_probability = 0, next_probability = 0, empty_probability = 0;
  bool inexplicable = false;
  std::vector<std::string> why;
};

struct PlanExplanation {
  std::size_t steps = 0;
  std::int64_t cost = 0;
  std::vector<std::string> public_goal;
  std::vector<std::string> goals_from_initial_state;
  bool has_model = false;
  std::string templates, label_scheme;
  double theta = 1, beta = 1;
  std::vector<std::string> start_next;  // a_0's predicted next label
  double start_next_probability = 0;
  std::vector<ActionExplanation> actions;
  std::vector<std::size_t> most_likely_inexplicable;  // step numbers
};

// The public goal G for a task: `atoms` as the task spells them, each a fluent atom of the task's
// goal G' (G ⊆ G': the watcher knows part of the robot's goal; anything else is
// std::invalid_argument naming the atom), or G' itself when `atoms` is empty.
std::vector<std::string> public_goal_atoms(const planner::Task& task, const std::vector<std::string>& atoms);

// `plan` must be valid for `task` (validate first: planner/validator.hpp); `public_goal` is G
// (atoms; those not fluent facts of the task are left out of the causal part); `model` may be
// null (the causal part only).
PlanExplanation explain_plan(const planner::Task& task, const std::vector<planner::OperatorId>& plan,
                             const std::vector<std::string>& public_goal, const ExplanationModel* model);

formats::Json explanation_json(const PlanExplanation& explanation);
// Aligned text for a person: one block per action, then the likely inexplicable ones, θ and β.
std::string explanation_text(const PlanExplanation& explanation);

}  // namespace explica::stages
