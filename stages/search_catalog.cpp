// The entries of search_catalog.hpp: the planner's registry, then FF-EXPD.
#include "stages/search_catalog.hpp"

#include <algorithm>

#include "planner/search/registry.hpp"

namespace explica::stages {

const std::vector<SearchChoice>& search_choices() {
  static const std::vector<SearchChoice> choices = [] {
    std::vector<SearchChoice> out;
    for (const auto& s : planner::search_registry()) out.push_back({std::string(s.name), std::string(s.summary), false});
    out.push_back({"ff-expd",
                   "FF-EXPD (paper Alg. 1, the synthesize stage) with a CRF model: FF steered towards plans the model "
                   "predicts a watcher can explain",
                   true});
    return out;
  }();
  return choices;
}

std::vector<std::string> search_choice_names() {
  std::vector<std::string> out;
  for (const auto& c : search_choices()) out.push_back(c.name);
  return out;
}

const SearchChoice* find_search_choice(const std::string& name) {
  const auto& all = search_choices();
  auto it = std::find_if(all.begin(), all.end(), [&](const SearchChoice& c) { return c.name == name; });
  return it == all.end() ? nullptr : &*it;
}

}  // namespace explica::stages
