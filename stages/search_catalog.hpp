#pragma once
// Every search explica runs, for the flags, parameter checks and help texts that list them all:
// the planner's (planner/search/registry.hpp, run by planner::solve_task), then those this layer
// adds on top because they need more than a task — FF-EXPD (synthesize.hpp), which needs a CRF
// model.  The one place a model-steered search is named; `explica plan --search`, its help text
// and the Python module's plan() read this list.
#include <string>
#include <vector>

namespace explica::stages {

struct SearchChoice {
  std::string name;     // "ff", ..., "ff-expd"
  std::string summary;  // one line for help texts
  // Run by stages::synthesize_task with a model (FF-EXPD), not by planner::solve_task.
  bool needs_model = false;
};

// The planner's searches in registry order, then FF-EXPD.
const std::vector<SearchChoice>& search_choices();
std::vector<std::string> search_choice_names();
// nullptr for an unknown name.
const SearchChoice* find_search_choice(const std::string& name);

}  // namespace explica::stages
