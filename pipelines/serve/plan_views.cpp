// Plan views for the labeling page (plan_views.hpp): the rover and blocks views simulate on the
// stages' own abstractions; the generic view grounds the plan's PDDL with the planner.
#include "pipelines/serve/plan_views.hpp"

#include <stdexcept>

#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/blocks/blocks_world.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_layout.hpp"
#include "stages/rover/rover_simulator.hpp"
#include "stages/task_set.hpp"

namespace explica::pipelines::serve {
namespace {

using formats::Json;

bool has_attribute(const formats::Problem& problem, std::string_view key) {
  for (const auto& kv : problem.attributes)
    if (kv.key == key) return true;
  return false;
}

bool is_rover(const formats::Plan& plan) { return has_attribute(plan.problem, stages::rover::kLayoutAttribute); }
bool is_blocks(const formats::Plan& plan) { return has_attribute(plan.problem, stages::blocks::kLayoutAttribute); }

Json cells_of_mask(const std::vector<int>& cells, std::uint32_t mask) {
  Json out = Json::array();
  for (std::size_t k = 0; k < cells.size(); ++k)
    if (mask >> k & 1u) out.push_back(cells[k]);
  return out;
}

Json rover_view(const formats::Plan& plan, Json view) {
  namespace rv = stages::rover;
  const rv::RoverLayout layout = rv::layout_of(plan.problem);
  const auto states = rv::simulate(layout, plan.actions);
  Json names = Json::array();
  for (int c = 0; c < layout.cell_count(); ++c) names.push_back(layout.cell_name(c));
  view["scene"] = {{"width", layout.width},           {"height", layout.height}, {"cell_names", std::move(names)},
                   {"resources", layout.resources},   {"storage", layout.storage},
                   {"observations", layout.observations}, {"obstacles", Json::array()}};
  Json out = Json::array();
  for (const auto& s : states)
    out.push_back({{"rover", s.position},
                   {"loaded", s.loaded},
                   {"resources", cells_of_mask(layout.resources, s.resources_left)},
                   {"stored", cells_of_mask(layout.storage, s.stored)},
                   {"observed", cells_of_mask(layout.observations, s.observed)}});
  view["states"] = std::move(out);
  return view;
}

Json blocks_view(const formats::Plan& plan, Json view) {
  namespace bw = stages::blocks;
  const bw::BlocksLayout layout = bw::layout_of(plan.problem);
  const auto states = bw::simulate(layout, plan.actions);
  view["scene"] = {{"tower_height", layout.tower_height}};
  Json out = Json::array();
  for (const auto& s : states) {
    // Towers from the table up, in order of their bottom block, so a tower keeps its place.
    Json stacks = Json::array();
    for (int b = 0; b < layout.block_count(); ++b) {
      if (s.below[static_cast<std::size_t>(b)] != bw::BlocksState::kTable) continue;
      Json tower = Json::array();
      for (int top = b; top >= 0;) {
        tower.push_back(layout.names[static_cast<std::size_t>(top)]);
        int above = -1;
        for (int c = 0; c < layout.block_count(); ++c)
          if (s.below[static_cast<std::size_t>(c)] == top) above = c;
        top = above;
      }
      stacks.push_back(std::move(tower));
    }
    const int held = s.held();
    out.push_back({{"stacks", std::move(stacks)},
                   {"held", held >= 0 ? Json(layout.names[static_cast<std::size_t>(held)]) : Json(nullptr)},
                   {"declared", s.tower_declared}});
  }
  view["states"] = std::move(out);
  return view;
}

Json generic_view(const formats::Plan& plan, Json view) {
  const planner::Task task = planner::load_task(plan.problem.domain_pddl, plan.problem.domain_name + ".pddl",
                                                plan.problem.problem_pddl, plan.problem.problem_id + ".pddl");
  const auto validation = planner::validate_plan(task, plan.actions);
  if (validation.operators.size() != plan.actions.size()) throw std::invalid_argument(validation.reason);
  const auto states = planner::simulate(task, validation.operators);
  view["scene"] = {{"static_atoms", task.static_facts().size()}};
  Json out = Json::array();
  for (std::size_t i = 0; i < states.size(); ++i) {
    Json added = Json::array(), deleted = Json::array();
    if (i > 0)
      for (std::size_t f = 0; f < task.num_facts(); ++f) {
        const auto id = static_cast<planner::FactId>(f);
        const bool before = states[i - 1].test(id), after = states[i].test(id);
        if (after && !before) added.push_back(task.fact_name(id));
        if (before && !after) deleted.push_back(task.fact_name(id));
      }
    out.push_back({{"atoms", task.atoms(states[i])}, {"added", std::move(added)}, {"deleted", std::move(deleted)}});
  }
  view["states"] = std::move(out);
  return view;
}

}  // namespace

std::vector<std::string> domain_tasks(const formats::Plan& plan, const std::vector<std::string>& given, bool given_sets,
                                      bool* label_sets) {
  if (!given.empty()) {  // the researcher's explicit choice wins, on any domain
    if (label_sets) *label_sets = given_sets;
    return given;
  }
  const stages::TaskSet set = stages::task_set_of(plan.problem);
  if (set.names.empty())
    throw std::invalid_argument("plan '" + plan.plan_id + "': its public goal is empty and its domain '" +
                                plan.problem.domain_name + "' declares no tasks; give them with --tasks A,B,C or FILE");
  if (label_sets) *label_sets = set.sets;
  return set.names;
}

formats::Json plan_view(const formats::Plan& plan, const std::vector<std::string>& tasks, ViewKind kind,
                        bool label_sets) {
  Json view;
  view["plan_id"] = plan.plan_id;
  view["domain"] = plan.problem.domain_name;
  view["tasks"] = tasks;
  view["label_sets"] = label_sets;
  view["actions"] = plan.actions;
  view["public_goal"] = plan.problem.public_goal;
  try {
    if (kind == ViewKind::automatic && is_rover(plan)) {
      view["view"] = "rover";
      return rover_view(plan, std::move(view));
    }
    if (kind == ViewKind::automatic && is_blocks(plan)) {
      view["view"] = "blocks";
      return blocks_view(plan, std::move(view));
    }
    view["view"] = "generic";
    return generic_view(plan, std::move(view));
  } catch (const std::exception& e) {
    throw std::invalid_argument("plan '" + plan.plan_id + "': cannot be shown: " + e.what());
  }
}

}  // namespace explica::pipelines::serve
