#pragma once
// One rover problem as the generator drew it: the grid, where the rover starts and where the
// resources, storage areas, observation sites and hidden goals are.  Labelers and the exact
// solver work on this abstraction, so they need no PDDL parsing; it travels inside the
// Problem record as the JSON attribute "rover.layout".
//
// Cells are numbered row-major, 0 .. width*height-1, 4-neighbour adjacency, distances are grid
// (Manhattan) distances.  The PDDL object of cell i is cell_names[i] ("l<i>" when cell_names is
// empty); a name permutation only rewrites cell_names, the geometry stays.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages::rover {

inline constexpr std::string_view kLayoutAttribute = "rover.layout";
inline constexpr std::string_view kDomainName = "rover";

struct RoverLayout {
  int width = 4;
  int height = 4;
  int rover = 0;                  // start cell
  std::vector<int> resources;     // RE
  std::vector<int> storage;       // ST, each holds one resource
  std::vector<int> observations;  // OB
  std::vector<int> hidden;        // cells to visit: G' minus G
  std::vector<std::string> cell_names;

  int cell_count() const { return width * height; }
  std::string cell_name(int cell) const;
  int cell_named(std::string_view name) const;  // -1 when no cell has that name
  int distance(int a, int b) const;
  bool adjacent(int a, int b) const { return distance(a, b) == 1; }
  // Neighbours in increasing cell order (the solver's deterministic successor order).
  std::vector<int> neighbours(int cell) const;

  // The part the human knows (grid, rover, RE, ST, OB; no hidden goals, no names): problems that
  // share it share P(s), so it keys the solver's cache.
  std::string public_key() const;
  // Throws std::invalid_argument unless every position is on the grid and no two coincide.
  void check() const;
};

std::string layout_to_json(const RoverLayout& layout);
RoverLayout layout_from_json(std::string_view json);  // throws std::invalid_argument
// The layout stored in a Problem's attributes; throws std::invalid_argument when absent.
RoverLayout layout_of(const formats::Problem& problem);

// G as ground atoms: (stored s) for each storage area, (observed o) for each observation site.
std::vector<std::string> public_goal_atoms(const RoverLayout& layout);
// G' minus G: (visited h) for each hidden goal.
std::vector<std::string> hidden_goal_atoms(const RoverLayout& layout);
// The robot's task: init from the layout, goal G'.
std::string problem_pddl(const RoverLayout& layout, std::string_view problem_name);
// The text of datasets/rover/domain.pddl (a test keeps the two identical).
std::string_view domain_pddl();

}  // namespace explica::stages::rover
