#include "stages/rover/rover_layout.hpp"

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "formats/bounded_text.hpp"

namespace explica::stages::rover {

std::string RoverLayout::cell_name(int cell) const {
  if (!cell_names.empty()) return cell_names.at(static_cast<std::size_t>(cell));
  return "l" + std::to_string(cell);
}

int RoverLayout::cell_named(std::string_view name) const {
  if (!cell_names.empty()) {
    const auto it = std::find(cell_names.begin(), cell_names.end(), name);
    return it == cell_names.end() ? -1 : static_cast<int>(it - cell_names.begin());
  }
  if (name.size() < 2 || name[0] != 'l') return -1;
  int cell = 0;
  for (char ch : name.substr(1)) {
    if (ch < '0' || ch > '9' || cell > cell_count()) return -1;
    cell = cell * 10 + (ch - '0');
  }
  if (name.size() > 2 && name[1] == '0') return -1;  // "l01" is not l1
  return cell < cell_count() ? cell : -1;
}

int RoverLayout::distance(int a, int b) const {
  return std::abs(a % width - b % width) + std::abs(a / width - b / width);
}

std::vector<int> RoverLayout::neighbours(int cell) const {
  std::vector<int> result;
  const int row = cell / width, column = cell % width;
  if (row > 0) result.push_back(cell - width);
  if (column > 0) result.push_back(cell - 1);
  if (column + 1 < width) result.push_back(cell + 1);
  if (row + 1 < height) result.push_back(cell + width);
  return result;
}

std::string RoverLayout::public_key() const {
  std::string key = std::to_string(width) + "x" + std::to_string(height) + " r" + std::to_string(rover);
  auto append = [&key](char tag, const std::vector<int>& cells) {
    key += ' ';
    key += tag;
    for (int cell : cells) key += "," + std::to_string(cell);
  };
  append('R', resources);
  append('S', storage);
  append('O', observations);
  return key;
}

void RoverLayout::check() const {
  if (width < 1 || height < 1) throw std::invalid_argument("rover layout: grid must be at least 1x1");
  if (!cell_names.empty()) {
    if (static_cast<int>(cell_names.size()) != cell_count())
      throw std::invalid_argument("rover layout: cell_names must name every cell");
    if (std::set<std::string>(cell_names.begin(), cell_names.end()).size() != cell_names.size())
      throw std::invalid_argument("rover layout: two cells share a name");
  }
  std::set<int> used;
  auto place = [&](int cell, const char* what) {
    if (cell < 0 || cell >= cell_count())
      throw std::invalid_argument(std::string("rover layout: ") + what + " cell " + std::to_string(cell) + " is off the grid");
    if (!used.insert(cell).second)
      throw std::invalid_argument(std::string("rover layout: ") + what + " cell " + std::to_string(cell) + " is already taken");
  };
  place(rover, "rover");
  for (int c : resources) place(c, "resource");
  for (int c : storage) place(c, "storage");
  for (int c : observations) place(c, "observation");
  for (int c : hidden) place(c, "hidden-goal");
  if (resources.size() < storage.size())
    throw std::invalid_argument("rover layout: fewer resources than storage areas, G is unsolvable");
}

std::string layout_to_json(const RoverLayout& layout) {
  nlohmann::ordered_json j;
  j["width"] = layout.width;
  j["height"] = layout.height;
  j["rover"] = layout.rover;
  j["resources"] = layout.resources;
  j["storage"] = layout.storage;
  j["observations"] = layout.observations;
  j["hidden"] = layout.hidden;
  // Names always written: a name permutation that rewrites attribute values token by token
  // (stages/permute) then keeps the layout pointing at the renamed objects.
  std::vector<std::string> names;
  for (int c = 0; c < layout.cell_count(); ++c) names.push_back(layout.cell_name(c));
  j["cell_names"] = names;
  return j.dump();
}

RoverLayout layout_from_json(std::string_view text) {
  RoverLayout layout;
  // A layout is a flat object of lists: refuse deep nesting before nlohmann builds (and later
  // destroys, recursively) the tree, since the text comes from a record a user may have made.
  if (formats::json_nesting_exceeds(text, 8) != std::string_view::npos)
    throw std::invalid_argument("rover layout: JSON nested deeper than 8 levels");
  try {
    const auto j = nlohmann::json::parse(text);
    layout.width = j.at("width").get<int>();
    layout.height = j.at("height").get<int>();
    layout.rover = j.at("rover").get<int>();
    layout.resources = j.at("resources").get<std::vector<int>>();
    layout.storage = j.at("storage").get<std::vector<int>>();
    layout.observations = j.at("observations").get<std::vector<int>>();
    layout.hidden = j.value("hidden", std::vector<int>{});
    layout.cell_names = j.value("cell_names", std::vector<std::string>{});
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("rover layout: ") + e.what());
  }
  layout.check();
  return layout;
}

RoverLayout layout_of(const formats::Problem& problem) {
  for (const auto& attribute : problem.attributes)
    if (attribute.key == kLayoutAttribute) return layout_from_json(attribute.value);
  throw std::invalid_argument("problem '" + problem.problem_id + "' has no " + std::string(kLayoutAttribute) +
                              " attribute (not made by the rover generator?)");
}

std::vector<std::string> public_goal_atoms(const RoverLayout& layout) {
  std::vector<std::string> atoms;
  for (int c : layout.storage) atoms.push_back("(stored " + layout.cell_name(c) + ")");
  for (int c : layout.observations) atoms.push_back("(observed " + layout.cell_name(c) + ")");
  return atoms;
}

std::vector<std::string> hidden_goal_atoms(const RoverLayout& layout) {
  std::vector<std::string> atoms;
  for (int c : layout.hidden) atoms.push_back("(visited " + layout.cell_name(c) + ")");
  return atoms;
}

std::string problem_pddl(const RoverLayout& layout, std::string_view problem_name) {
  std::string text = "(define (problem " + std::string(problem_name) + ")\n  (:domain rover)\n  (:objects";
  for (int c = 0; c < layout.cell_count(); ++c) text += " " + layout.cell_name(c);
  text += " - location)\n  (:init\n    (at " + layout.cell_name(layout.rover) + ") (visited " +
          layout.cell_name(layout.rover) + ") (unloaded)\n";
  for (int c = 0; c < layout.cell_count(); ++c) {
    text += "   ";
    for (int n : layout.neighbours(c)) text += " (adjacent " + layout.cell_name(c) + " " + layout.cell_name(n) + ")";
    text += "\n";
  }
  auto facts = [&](const char* predicate, const std::vector<int>& cells) {
    if (cells.empty()) return;
    text += "   ";
    for (int c : cells) text += std::string(" (") + predicate + " " + layout.cell_name(c) + ")";
    text += "\n";
  };
  facts("resource-at", layout.resources);
  facts("storage", layout.storage);
  facts("storage-empty", layout.storage);
  facts("observation-site", layout.observations);
  text += "  )\n  (:goal (and";
  for (const auto& atom : public_goal_atoms(layout)) text += " " + atom;
  for (const auto& atom : hidden_goal_atoms(layout)) text += " " + atom;
  text += ")))\n";
  return text;
}

std::string_view domain_pddl() {
  static const std::string text = R"PDDL(; The rover of Zhang et al. (ICRA 2017), Fig. 2 and Sec. V.A: a rover on a grid collects
; resources, stores them in storage areas and makes observations.  Every action costs 1 (the
; paper's data synthesis assumes uniform costs), so no :action-costs.
; Hidden goals are cells the rover must visit: navigate marks its destination (visited ?to);
; the problem's initial state marks the start cell visited.
(define (domain rover)
  (:requirements :strips :typing)
  (:types location)
  (:predicates
    (at ?l - location)                 ; the rover is at ?l
    (adjacent ?from ?to - location)    ; 4-neighbour grid cells
    (visited ?l - location)
    (resource-at ?l - location)        ; an uncollected resource lies at ?l
    (loaded)
    (unloaded)
    (storage ?l - location)            ; ?l is a storage area, holding one resource
    (storage-empty ?l - location)
    (stored ?l - location)             ; public goal: storage area ?l is non-empty
    (observation-site ?l - location)
    (observed ?l - location))          ; public goal: ?l has been observed

  (:action navigate
    :parameters (?from ?to - location)
    :precondition (and (at ?from) (adjacent ?from ?to))
    :effect (and (not (at ?from)) (at ?to) (visited ?to)))

  (:action load
    :parameters (?l - location)
    :precondition (and (at ?l) (resource-at ?l) (unloaded))
    :effect (and (not (resource-at ?l)) (not (unloaded)) (loaded)))

  (:action unload
    :parameters (?l - location)
    :precondition (and (at ?l) (loaded) (storage ?l) (storage-empty ?l))
    :effect (and (not (loaded)) (unloaded) (not (storage-empty ?l)) (stored ?l)))

  (:action observe
    :parameters (?l - location)
    :precondition (and (at ?l) (observation-site ?l))
    :effect (observed ?l)))
)PDDL";
  return text;
}

}  // namespace explica::stages::rover
