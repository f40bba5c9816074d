#pragma once
// Sample records of every type, for codec and file tests.
#include <string>
#include <vector>

#include "formats/records.hpp"

namespace explica::test {

inline formats::Problem sample_problem(int i) {
  formats::Problem p;
  p.problem_id = "rover-" + std::to_string(i);
  p.group_id = "g" + std::to_string(i / 3);
  p.domain_name = "rover";
  p.domain_pddl = "(define (domain rover) (:requirements :strips))";
  p.problem_pddl = "(define (problem p" + std::to_string(i) + ") (:domain rover))";
  p.public_goal = {"(stored l3)", "(observed l7)"};
  p.hidden_goal = {"(visited l" + std::to_string(i % 16) + ")"};
  p.seed = 1000u + static_cast<unsigned>(i);
  p.attributes = {{"max_hidden", "3"}, {"grid", "4x4"}};
  return p;
}

inline formats::Plan sample_plan(int i) {
  formats::Plan plan;
  plan.plan_id = "plan-" + std::to_string(i);
  plan.problem = sample_problem(i);
  plan.planner = "ff";
  plan.status = "solved";
  for (int k = 0; k < 5 + i % 7; ++k) plan.actions.push_back("(navigate l" + std::to_string(k) + " l" + std::to_string(k + 1) + ")");
  plan.cost = static_cast<double>(plan.actions.size());
  plan.statistics.expansions = 40u + static_cast<unsigned>(i);
  plan.statistics.evaluations = 90u + static_cast<unsigned>(i);
  return plan;
}

inline formats::LabeledPlan sample_labeled_plan(int i) {
  formats::LabeledPlan lp;
  lp.plan = sample_plan(i);
  lp.labeler = "rover-oracle";
  lp.labels.push_back({{"START"}, {"C"}});
  for (std::size_t k = 0; k < lp.plan.actions.size(); ++k)
    lp.labels.push_back(k % 3 == 2 ? formats::StepLabel{} : formats::StepLabel{{"C"}, {"S"}});
  return lp;
}

inline formats::FeatureSequence sample_feature_sequence(int i) {
  formats::FeatureSequence fs;
  fs.sequence_id = "seq-" + std::to_string(i);
  fs.group_id = "g" + std::to_string(i / 4);
  fs.templates = "action,action_args,state";
  for (int k = 0; k < 4; ++k) {
    formats::FeatureItem item;
    item.attributes = {{"action=navigate", 1.0}, {"state=(at l" + std::to_string(k) + ")", 1.0}, {"h_ff", 0.25 * k}};
    item.label = k % 2 ? "C>S" : "-";
    fs.items.push_back(item);
  }
  return fs;
}

inline formats::Score sample_score(int i) {
  formats::Score s;
  s.plan_id = "plan-" + std::to_string(i);
  s.group_id = "g";
  s.candidate_set = "G" + std::to_string(i % 5);
  s.model = "0123456789abcdef0123456789abcdef";
  s.predicted = {{{"START"}, {"C"}}, {{"C"}, {}}};
  s.theta = 0.5 + 0.01 * i;
  s.beta = 0.25;
  s.plan_length = 1;
  s.plan_cost = 1;
  return s;
}

}  // namespace explica::test
