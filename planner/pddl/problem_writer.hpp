#pragma once
// Prints a parsed problem back as PDDL, optionally renaming its objects (the permute stage makes
// name-permuted copies of a problem this way, without touching the domain's constants).
#include <map>
#include <string>

#include "planner/pddl/model.hpp"

namespace explica::planner {

// `rename` maps object names to new names; objects it does not mention keep theirs.
std::string write_problem(const Problem& problem, const std::map<std::string, std::string>& rename = {});

// "(p a b)" with every argument renamed through `rename` (the head is kept).
std::string rename_atom_text(const std::string& atom, const std::map<std::string, std::string>& rename);

}  // namespace explica::planner
