#include "stages/blocks/blocks_world.hpp"

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <set>

#include "formats/bounded_text.hpp"

namespace explica::stages::blocks {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return out;
}

std::vector<std::string> tokens_of(std::string_view text) {
  std::vector<std::string> tokens;
  std::string token;
  for (char ch : text) {
    if (ch == '(' || ch == ')' || std::isspace(static_cast<unsigned char>(ch))) {
      if (!token.empty()) tokens.push_back(lower(token));
      token.clear();
    } else {
      token += ch;
    }
  }
  if (!token.empty()) tokens.push_back(lower(token));
  return tokens;
}


}  // namespace

int BlocksLayout::block_named(std::string_view name) const {
  const std::string wanted = lower(name);
  for (int b = 0; b < block_count(); ++b)
    if (lower(names[static_cast<std::size_t>(b)]) == wanted) return b;
  return -1;
}

std::string BlocksLayout::level_name(int level) const {
  if (level == 1) return "h1";  // a domain constant: never renamed
  if (!level_names.empty()) return level_names.at(static_cast<std::size_t>(level - 2));
  return "h" + std::to_string(level);
}

int BlocksLayout::level_named(std::string_view name) const {
  const std::string wanted = lower(name);
  for (int l = 1; l <= block_count(); ++l)
    if (lower(level_name(l)) == wanted) return l;
  return -1;
}

bool BlocksLayout::is_heavy(int block) const { return std::binary_search(heavy.begin(), heavy.end(), block); }

void BlocksLayout::check() const {
  if (names.empty() || block_count() > kMaxBlocks)
    throw std::invalid_argument("blocks layout: 1.." + std::to_string(kMaxBlocks) + " blocks");
  std::set<std::string> distinct;
  for (const auto& n : names) distinct.insert(lower(n));
  if (distinct.size() != names.size()) throw std::invalid_argument("blocks layout: two blocks share a name");
  std::vector<int> seen(names.size(), 0);
  for (const auto& stack : stacks) {
    if (stack.empty()) throw std::invalid_argument("blocks layout: empty stack");
    for (int b : stack) {
      if (b < 0 || b >= block_count()) throw std::invalid_argument("blocks layout: unknown block " + std::to_string(b));
      ++seen[static_cast<std::size_t>(b)];
    }
  }
  if (std::any_of(seen.begin(), seen.end(), [](int k) { return k != 1; }))
    throw std::invalid_argument("blocks layout: every block must be in exactly one stack");
  if (!std::is_sorted(heavy.begin(), heavy.end()) || std::adjacent_find(heavy.begin(), heavy.end()) != heavy.end())
    throw std::invalid_argument("blocks layout: heavy blocks must be listed once, in increasing order");
  for (int b : heavy)
    if (b < 0 || b >= block_count()) throw std::invalid_argument("blocks layout: unknown heavy block");
  if (tower_height < 1 || tower_height > block_count())
    throw std::invalid_argument("blocks layout: tower height must be 1..number of blocks");
  if (heavy_lift_cost < 0 || light_lift_cost < 0) throw std::invalid_argument("blocks layout: negative cost");
  if (!level_names.empty()) {
    if (static_cast<int>(level_names.size()) != block_count() - 1)
      throw std::invalid_argument("blocks layout: level_names must name levels 2..number of blocks");
    std::set<std::string> levels;
    for (const auto& n : level_names) levels.insert(lower(n));
    levels.insert("h1");
    if (levels.size() != level_names.size() + 1) throw std::invalid_argument("blocks layout: two levels share a name");
  }
}

std::string layout_to_json(const BlocksLayout& layout) {
  nlohmann::ordered_json j;
  j["names"] = layout.names;
  j["stacks"] = layout.stacks;
  j["heavy"] = layout.heavy;
  j["tower_height"] = layout.tower_height;
  j["heavy_lift_cost"] = layout.heavy_lift_cost;
  j["light_lift_cost"] = layout.light_lift_cost;
  // Written always, like the block names: a name permutation that renames level objects
  // (stages/permute rewrites attribute values token by token) keeps the layout right.
  std::vector<std::string> levels;
  for (int l = 2; l <= layout.block_count(); ++l) levels.push_back(layout.level_name(l));
  j["level_names"] = levels;
  return j.dump();
}

BlocksLayout layout_from_json(std::string_view text) {
  BlocksLayout layout;
  // A layout is a flat object of lists: refuse deep nesting before nlohmann builds (and later
  // destroys, recursively) the tree, since the text comes from a record a user may have made.
  if (formats::json_nesting_exceeds(text, 8) != std::string_view::npos)
    throw std::invalid_argument("blocks layout: JSON nested deeper than 8 levels");
  try {
    const auto j = nlohmann::json::parse(text);
    layout.names = j.at("names").get<std::vector<std::string>>();
    layout.stacks = j.at("stacks").get<std::vector<std::vector<int>>>();
    layout.heavy = j.at("heavy").get<std::vector<int>>();
    layout.tower_height = j.at("tower_height").get<int>();
    layout.heavy_lift_cost = j.value("heavy_lift_cost", 4);
    layout.light_lift_cost = j.value("light_lift_cost", 1);
    layout.level_names = j.value("level_names", std::vector<std::string>{});
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("blocks layout: ") + e.what());
  }
  layout.check();
  return layout;
}

BlocksLayout layout_of(const formats::Problem& problem) {
  for (const auto& attribute : problem.attributes)
    if (attribute.key == kLayoutAttribute) return layout_from_json(attribute.value);
  throw std::invalid_argument("problem '" + problem.problem_id + "' has no " + std::string(kLayoutAttribute) +
                              " attribute (not made by the blocks generator?)");
}

std::vector<std::string> goal_atoms() { return {"(tower-built)"}; }

std::string problem_pddl(const BlocksLayout& layout, std::string_view problem_name) {
  const int n = layout.block_count();
  std::string text = "(define (problem " + std::string(problem_name) + ")\n  (:domain heavy-blocks)\n  (:objects";
  for (const auto& name : layout.names) text += " " + name;
  text += " - block";
  if (n > 1) {
    for (int l = 2; l <= n; ++l) text += " " + layout.level_name(l);
    text += " - level";
  }
  text += ")\n  (:init\n    (handempty) (tower-level " + layout.level_name(layout.tower_height) + ")\n    (= (total-cost) 0)\n   ";
  for (int l = 1; l < n; ++l) text += " (next " + layout.level_name(l) + " " + layout.level_name(l + 1) + ")";
  text += "\n";
  for (const auto& stack : layout.stacks) {
    text += "   ";
    for (std::size_t k = 0; k < stack.size(); ++k) {
      const std::string& name = layout.names[static_cast<std::size_t>(stack[k])];
      if (k == 0) text += " (ontable " + name + ")";
      else text += " (on " + name + " " + layout.names[static_cast<std::size_t>(stack[k - 1])] + ")";
      text += " (level-of " + name + " " + layout.level_name(static_cast<int>(k) + 1) + ")";
    }
    text += " (clear " + layout.names[static_cast<std::size_t>(stack.back())] + ")\n";
  }
  text += "   ";
  for (int b = 0; b < n; ++b)
    text += " (= (lift-cost " + layout.names[static_cast<std::size_t>(b)] + ") " + std::to_string(layout.lift_cost(b)) + ")";
  text += "\n  )\n  (:goal (tower-built))\n  (:metric minimize (total-cost)))\n";
  return text;
}

bool BlocksState::clear(int block) const {
  if (below[static_cast<std::size_t>(block)] == kHeld) return false;
  return std::find(below.begin(), below.end(), block) == below.end();
}

int BlocksState::held() const {
  const auto it = std::find(below.begin(), below.end(), kHeld);
  return it == below.end() ? -1 : static_cast<int>(it - below.begin());
}

int BlocksState::level(int block) const {
  int level = 0;
  for (int b = block; b != kTable; b = below[static_cast<std::size_t>(b)]) {
    if (below[static_cast<std::size_t>(b)] == kHeld) return 0;
    ++level;
  }
  return level;
}

bool BlocksState::tower_of(int height) const {
  for (std::size_t b = 0; b < below.size(); ++b)
    if (level(static_cast<int>(b)) == height) return true;
  return false;
}

std::uint64_t BlocksState::key() const {
  std::uint64_t key = tower_declared ? 1 : 0;
  for (int b : below) key = key << 4 | static_cast<std::uint64_t>(b + 2);
  return key;
}

BlocksState initial_state(const BlocksLayout& layout) {
  BlocksState state;
  state.below.assign(static_cast<std::size_t>(layout.block_count()), BlocksState::kTable);
  for (const auto& stack : layout.stacks)
    for (std::size_t k = 1; k < stack.size(); ++k) state.below[static_cast<std::size_t>(stack[k])] = stack[k - 1];
  return state;
}

BlocksAction parse_action(const BlocksLayout& layout, std::string_view text) {
  const auto tokens = tokens_of(text);
  auto fail = [&](const std::string& why) { return BlocksPlanError("'" + std::string(text) + "': " + why); };
  if (tokens.empty()) throw fail("empty action");
  auto block = [&](std::size_t k) {
    const int b = layout.block_named(tokens[k]);
    if (b < 0) throw fail("unknown block '" + tokens[k] + "'");
    return b;
  };
  auto level = [&](std::size_t k) {
    const int l = layout.level_named(tokens[k]);
    if (l < 1) throw fail("unknown level '" + tokens[k] + "'");
    return l;
  };
  auto arity = [&](std::size_t n) {
    if (tokens.size() != n + 1) throw fail(tokens[0] + " takes " + std::to_string(n) + " arguments");
  };
  const std::string& name = tokens[0];
  if (name == "pick-up") { arity(1); return {BlocksActionKind::pick_up, block(1), -1, 1}; }
  if (name == "put-down") { arity(1); return {BlocksActionKind::put_down, block(1), -1, 1}; }
  if (name == "unstack") { arity(3); return {BlocksActionKind::unstack, block(1), block(2), level(3)}; }
  if (name == "stack") {
    arity(4);
    const BlocksAction a{BlocksActionKind::stack, block(1), block(2), level(3)};
    if (level(4) != a.level + 1) throw fail("the second level must follow the first");
    return a;
  }
  if (name == "declare-tower") { arity(2); return {BlocksActionKind::declare_tower, block(1), -1, level(2)}; }
  throw fail("unknown blocks action '" + name + "'");
}

std::string action_text(const BlocksLayout& layout, const BlocksAction& a) {
  const std::string& x = layout.names[static_cast<std::size_t>(a.block)];
  switch (a.kind) {
    case BlocksActionKind::pick_up: return "(pick-up " + x + ")";
    case BlocksActionKind::put_down: return "(put-down " + x + ")";
    case BlocksActionKind::unstack:
      return "(unstack " + x + " " + layout.names[static_cast<std::size_t>(a.other)] + " " + layout.level_name(a.level) + ")";
    case BlocksActionKind::stack:
      return "(stack " + x + " " + layout.names[static_cast<std::size_t>(a.other)] + " " + layout.level_name(a.level) + " " +
             layout.level_name(a.level + 1) + ")";
    case BlocksActionKind::declare_tower: return "(declare-tower " + x + " " + layout.level_name(a.level) + ")";
  }
  return {};
}

int action_cost(const BlocksLayout& layout, const BlocksAction& a) {
  switch (a.kind) {
    case BlocksActionKind::pick_up:
    case BlocksActionKind::unstack: return layout.lift_cost(a.block);
    case BlocksActionKind::declare_tower: return 0;
    default: return 1;
  }
}

std::string inapplicability(const BlocksLayout& layout, const BlocksState& s, const BlocksAction& a) {
  const std::string& x = layout.names[static_cast<std::size_t>(a.block)];
  const int under = s.below[static_cast<std::size_t>(a.block)];
  switch (a.kind) {
    case BlocksActionKind::pick_up:
      if (under != BlocksState::kTable) return x + " is not on the table";
      if (!s.clear(a.block)) return x + " is not clear";
      if (s.held() >= 0) return "the hand is not empty";
      return {};
    case BlocksActionKind::put_down:
      if (under != BlocksState::kHeld) return x + " is not held";
      return {};
    case BlocksActionKind::unstack:
      if (under != a.other) return x + " is not on " + layout.names[static_cast<std::size_t>(a.other)];
      if (!s.clear(a.block)) return x + " is not clear";
      if (s.held() >= 0) return "the hand is not empty";
      if (s.level(a.block) != a.level) return x + " is not at level " + layout.level_name(a.level);
      return {};
    case BlocksActionKind::stack:
      if (under != BlocksState::kHeld) return x + " is not held";
      if (a.other == a.block || !s.clear(a.other)) return layout.names[static_cast<std::size_t>(a.other)] + " is not clear";
      if (s.level(a.other) != a.level) return layout.names[static_cast<std::size_t>(a.other)] + " is not at level " + layout.level_name(a.level);
      if (a.level + 1 > layout.block_count()) return "no level above " + layout.level_name(a.level);
      return {};
    case BlocksActionKind::declare_tower:
      if (a.level != layout.tower_height) return layout.level_name(a.level) + " is not the tower level";
      if (s.level(a.block) != a.level) return x + " is not at level " + layout.level_name(a.level);
      return {};
  }
  return "unknown action";
}

BlocksState apply(const BlocksLayout& layout, const BlocksState& s, const BlocksAction& a) {
  const std::string reason = inapplicability(layout, s, a);
  if (!reason.empty()) throw BlocksPlanError(action_text(layout, a) + " does not apply: " + reason);
  BlocksState next = s;
  auto& under = next.below[static_cast<std::size_t>(a.block)];
  switch (a.kind) {
    case BlocksActionKind::pick_up:
    case BlocksActionKind::unstack: under = BlocksState::kHeld; break;
    case BlocksActionKind::put_down: under = BlocksState::kTable; break;
    case BlocksActionKind::stack: under = a.other; break;
    case BlocksActionKind::declare_tower: next.tower_declared = true; break;
  }
  return next;
}

std::vector<BlocksAction> applicable_actions(const BlocksLayout& layout, const BlocksState& s) {
  std::vector<BlocksAction> actions;
  const int n = layout.block_count();
  const int held = s.held();
  if (held < 0) {
    for (int b = 0; b < n; ++b) {
      if (!s.clear(b)) continue;
      const int under = s.below[static_cast<std::size_t>(b)];
      if (under == BlocksState::kTable) actions.push_back({BlocksActionKind::pick_up, b, -1, 1});
      else actions.push_back({BlocksActionKind::unstack, b, under, s.level(b)});
    }
  } else {
    actions.push_back({BlocksActionKind::put_down, held, -1, 1});
    for (int b = 0; b < n; ++b)
      if (b != held && s.clear(b) && s.level(b) < n) actions.push_back({BlocksActionKind::stack, held, b, s.level(b)});
  }
  if (!s.tower_declared) {
    for (int b = 0; b < n; ++b)
      if (s.level(b) == layout.tower_height) {
        actions.push_back({BlocksActionKind::declare_tower, b, -1, layout.tower_height});
        break;  // one declaration is enough: they all lead to the same state
      }
  }
  return actions;
}

std::vector<BlocksState> simulate(const BlocksLayout& layout, const std::vector<std::string>& actions) {
  std::vector<BlocksState> states{initial_state(layout)};
  for (std::size_t i = 0; i < actions.size(); ++i) {
    try {
      states.push_back(apply(layout, states.back(), parse_action(layout, actions[i])));
    } catch (const BlocksPlanError& e) {
      throw BlocksPlanError("step " + std::to_string(i + 1) + ": " + e.what());
    }
  }
  return states;
}

std::string_view domain_pddl() {
  static const std::string text = R"PDDL(; Blocks world with heavy blocks (Zhang et al., ICRA 2017, Sec. V.B).  Lifting a block (pick-up,
; unstack) costs (lift-cost ?x): more for a heavy block than for a light one; put-down and stack
; cost 1.  The goal "a tower of height k" stays in STRIPS: every block on the table or in a
; stack knows its level (h1 = on the table, (next ?l ?m) orders the levels), and the zero-cost
; declare-tower needs a block at the problem's (tower-level ?l).
(define (domain heavy-blocks)
  (:requirements :strips :typing :action-costs)
  (:types block level)
  (:constants h1 - level)
  (:predicates
    (on ?x ?y - block)
    (ontable ?x - block)
    (clear ?x - block)
    (handempty)
    (holding ?x - block)
    (level-of ?x - block ?l - level)
    (next ?l ?m - level)
    (tower-level ?l - level)
    (tower-built))
  (:functions
    (total-cost) - number
    (lift-cost ?x - block) - number)

  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x) (not (level-of ?x h1))
                 (increase (total-cost) (lift-cost ?x))))

  (:action put-down
    :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (ontable ?x) (clear ?x) (handempty) (level-of ?x h1)
                 (increase (total-cost) 1)))

  (:action unstack
    :parameters (?x ?y - block ?l - level)
    :precondition (and (on ?x ?y) (clear ?x) (handempty) (level-of ?x ?l))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (handempty)) (not (level-of ?x ?l))
                 (increase (total-cost) (lift-cost ?x))))

  (:action stack
    :parameters (?x ?y - block ?l ?m - level)
    :precondition (and (holding ?x) (clear ?y) (level-of ?y ?l) (next ?l ?m))
    :effect (and (not (holding ?x)) (not (clear ?y)) (on ?x ?y) (clear ?x) (handempty) (level-of ?x ?m)
                 (increase (total-cost) 1)))

  (:action declare-tower
    :parameters (?x - block ?l - level)
    :precondition (and (level-of ?x ?l) (tower-level ?l))
    :effect (and (tower-built) (increase (total-cost) 0))))
)PDDL";
  return text;
}

}  // namespace explica::stages::blocks
