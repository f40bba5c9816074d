#pragma once
// Executes rover plans on the layout abstraction: exactly the semantics of
// datasets/rover/domain.pddl, with an error naming the step and the unmet precondition when an
// action does not apply.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "stages/rover/rover_layout.hpp"

namespace explica::stages::rover {

// Bit k of a mask refers to element k of the layout's list (resources, storage, ...).
struct RoverState {
  int position = 0;
  bool loaded = false;
  std::uint32_t resources_left = 0;
  std::uint32_t stored = 0;
  std::uint32_t observed = 0;
  std::uint32_t visited_hidden = 0;
  friend bool operator==(const RoverState&, const RoverState&) = default;
};

enum class RoverActionKind { navigate, load, unload, observe };

struct RoverAction {
  RoverActionKind kind = RoverActionKind::navigate;
  int from = 0;  // navigate: source; others: the action's cell
  int to = 0;    // navigate: destination; others: equal to from
};

class RoverPlanError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

RoverState initial_state(const RoverLayout& layout);
bool public_goal_reached(const RoverLayout& layout, const RoverState& state);  // G
bool full_goal_reached(const RoverLayout& layout, const RoverState& state);    // G'

// "(navigate l0 l1)", "(load l4)", ...: case-insensitive, any spacing; throws RoverPlanError for
// an unknown action or object.
RoverAction parse_action(const RoverLayout& layout, std::string_view text);
std::string action_text(const RoverLayout& layout, const RoverAction& action);

// Empty when `action` applies in `state`, else the reason.
std::string inapplicability(const RoverLayout& layout, const RoverState& state, const RoverAction& action);
// The successor; throws RoverPlanError when the action does not apply.
RoverState apply(const RoverLayout& layout, const RoverState& state, const RoverAction& action);

// s_0 .. s_N for a plan a_1 .. a_N; throws RoverPlanError naming the first bad step (1-based).
std::vector<RoverState> simulate(const RoverLayout& layout, const std::vector<std::string>& actions);

}  // namespace explica::stages::rover
