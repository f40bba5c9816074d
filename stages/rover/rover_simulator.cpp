#include "stages/rover/rover_simulator.hpp"

#include <algorithm>
#include <cctype>

namespace explica::stages::rover {
namespace {

int index_in(const std::vector<int>& cells, int cell) {
  const auto it = std::find(cells.begin(), cells.end(), cell);
  return it == cells.end() ? -1 : static_cast<int>(it - cells.begin());
}

std::uint32_t all_bits(std::size_t n) { return n >= 32 ? ~0u : (1u << n) - 1u; }

std::vector<std::string> tokens_of(std::string_view text) {
  std::vector<std::string> tokens;
  std::string token;
  for (char ch : text) {
    if (ch == '(' || ch == ')' || std::isspace(static_cast<unsigned char>(ch))) {
      if (!token.empty()) tokens.push_back(std::move(token));
      token.clear();
    } else {
      token += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    }
  }
  if (!token.empty()) tokens.push_back(std::move(token));
  return tokens;
}

}  // namespace

RoverState initial_state(const RoverLayout& layout) {
  RoverState state;
  state.position = layout.rover;
  state.resources_left = all_bits(layout.resources.size());
  return state;
}

bool public_goal_reached(const RoverLayout& layout, const RoverState& state) {
  return state.stored == all_bits(layout.storage.size()) && state.observed == all_bits(layout.observations.size());
}

bool full_goal_reached(const RoverLayout& layout, const RoverState& state) {
  return public_goal_reached(layout, state) && state.visited_hidden == all_bits(layout.hidden.size());
}

RoverAction parse_action(const RoverLayout& layout, std::string_view text) {
  const auto tokens = tokens_of(text);
  if (tokens.empty()) throw RoverPlanError("empty action");
  auto cell = [&](std::size_t k) {
    // Cell names compare case-insensitively, like PDDL names.
    int found = layout.cell_named(tokens[k]);
    if (found < 0 && !layout.cell_names.empty()) {
      for (int c = 0; c < layout.cell_count(); ++c) {
        std::string name = layout.cell_name(c);
        std::transform(name.begin(), name.end(), name.begin(), [](unsigned char ch) { return std::tolower(ch); });
        if (name == tokens[k]) found = c;
      }
    }
    if (found < 0) throw RoverPlanError("'" + std::string(text) + "': unknown location '" + tokens[k] + "'");
    return found;
  };
  const std::string& name = tokens[0];
  if (name == "navigate" || name == "nav") {
    if (tokens.size() != 3) throw RoverPlanError("'" + std::string(text) + "': navigate takes 2 locations");
    return {RoverActionKind::navigate, cell(1), cell(2)};
  }
  RoverActionKind kind;
  if (name == "load") kind = RoverActionKind::load;
  else if (name == "unload") kind = RoverActionKind::unload;
  else if (name == "observe" || name == "obs") kind = RoverActionKind::observe;
  else throw RoverPlanError("'" + std::string(text) + "': unknown rover action '" + name + "'");
  if (tokens.size() != 2) throw RoverPlanError("'" + std::string(text) + "': " + name + " takes 1 location");
  const int c = cell(1);
  return {kind, c, c};
}

std::string action_text(const RoverLayout& layout, const RoverAction& action) {
  switch (action.kind) {
    case RoverActionKind::navigate:
      return "(navigate " + layout.cell_name(action.from) + " " + layout.cell_name(action.to) + ")";
    case RoverActionKind::load: return "(load " + layout.cell_name(action.from) + ")";
    case RoverActionKind::unload: return "(unload " + layout.cell_name(action.from) + ")";
    case RoverActionKind::observe: return "(observe " + layout.cell_name(action.from) + ")";
  }
  return {};
}

std::string inapplicability(const RoverLayout& layout, const RoverState& state, const RoverAction& action) {
  const std::string here = layout.cell_name(action.from);
  if (state.position != action.from) return "the rover is at " + layout.cell_name(state.position) + ", not at " + here;
  switch (action.kind) {
    case RoverActionKind::navigate:
      if (!layout.adjacent(action.from, action.to)) return here + " and " + layout.cell_name(action.to) + " are not adjacent";
      return {};
    case RoverActionKind::load: {
      const int k = index_in(layout.resources, action.from);
      if (k < 0 || !(state.resources_left >> k & 1u)) return "no resource lies at " + here;
      if (state.loaded) return "the rover is already loaded";
      return {};
    }
    case RoverActionKind::unload: {
      const int k = index_in(layout.storage, action.from);
      if (k < 0) return here + " is not a storage area";
      if (state.stored >> k & 1u) return "the storage area at " + here + " is not empty";
      if (!state.loaded) return "the rover is not loaded";
      return {};
    }
    case RoverActionKind::observe:
      if (index_in(layout.observations, action.from) < 0) return here + " is not an observation site";
      return {};
  }
  return "unknown action";
}

RoverState apply(const RoverLayout& layout, const RoverState& state, const RoverAction& action) {
  const std::string reason = inapplicability(layout, state, action);
  if (!reason.empty()) throw RoverPlanError(action_text(layout, action) + " does not apply: " + reason);
  RoverState next = state;
  switch (action.kind) {
    case RoverActionKind::navigate: {
      next.position = action.to;
      const int k = index_in(layout.hidden, action.to);
      if (k >= 0) next.visited_hidden |= 1u << k;
      break;
    }
    case RoverActionKind::load:
      next.loaded = true;
      next.resources_left &= ~(1u << index_in(layout.resources, action.from));
      break;
    case RoverActionKind::unload:
      next.loaded = false;
      next.stored |= 1u << index_in(layout.storage, action.from);
      break;
    case RoverActionKind::observe:
      next.observed |= 1u << index_in(layout.observations, action.from);
      break;
  }
  return next;
}

std::vector<RoverState> simulate(const RoverLayout& layout, const std::vector<std::string>& actions) {
  std::vector<RoverState> states{initial_state(layout)};
  states.reserve(actions.size() + 1);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    try {
      states.push_back(apply(layout, states.back(), parse_action(layout, actions[i])));
    } catch (const RoverPlanError& e) {
      throw RoverPlanError("step " + std::to_string(i + 1) + ": " + e.what());
    }
  }
  return states;
}

}  // namespace explica::stages::rover
