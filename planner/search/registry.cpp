// The entries of registry.hpp: every search and heuristic of the planner, once.
#include "planner/search/registry.hpp"

#include <algorithm>


namespace explica::planner {

namespace {

template <class E>
std::unique_ptr<Evaluator> with_goal(const Task& task, std::optional<Goal> goal) {
  return std::make_unique<E>(task, std::move(goal));
}

std::unique_ptr<Evaluator> blind(const Task& task, std::optional<Goal>) { return std::make_unique<BlindEvaluator>(task); }

SearchResult run_ff(const Task& task, Evaluator& evaluator, const SearchLimits& limits, const FfTechniques& techniques) {
  EhcOptions o;
  o.limits = limits;
  o.techniques = techniques;
  return enforced_hill_climbing(task, evaluator, o);
}

// FF with h_FF on a unit-cost task: FF 2.3's own layered relaxed plans (helpful actions in its order).
std::unique_ptr<Evaluator> ff_evaluator(const Task& task, std::string_view heuristic) {
  if (heuristic == "ff" && task.unit_cost())
    return std::make_unique<FfEvaluator>(task, std::nullopt, FfEvaluator::Extraction::layered);
  return make_evaluator(std::string(heuristic), task);
}

SearchResult run_gbfs(const Task& task, Evaluator& evaluator, const SearchLimits& limits, const FfTechniques&) {
  GbfsOptions o;
  o.limits = limits;
  return greedy_best_first(task, evaluator, o);
}

SearchResult run_astar(const Task& task, Evaluator& evaluator, const SearchLimits& limits, const FfTechniques&) {
  AstarOptions o;
  o.limits = limits;
  return astar(task, evaluator, o);
}

}  // namespace

const std::vector<HeuristicEntry>& heuristic_registry() {
  static const std::vector<HeuristicEntry> entries = {
      {"ff", "h_FF with helpful actions (FF 2.3's relaxed plans for ff on unit-cost tasks)", &with_goal<FfEvaluator>},
      {"add", "h_add", &with_goal<AddEvaluator>},
      {"max", "h_max (admissible)", &with_goal<MaxEvaluator>},
      {"lmcut", "LM-cut (admissible)", &with_goal<LmCutEvaluator>},
      {"blind", "0 at goals, else the cheapest action's cost (admissible)", &blind},
  };
  return entries;
}

const std::vector<SearchEntry>& search_registry() {
  static const std::vector<SearchEntry> entries = {
      {"ff", "FF 2.3: enforced hill climbing with helpful actions per goal agenda entry, added-goal deletion, "
             "best-first fallback",
       "ff", true, &run_ff, &ff_evaluator},
      {"gbfs", "greedy best-first search with preferred operators (Fast Downward's eager GBFS)", "ff", false, &run_gbfs},
      {"astar", "A*, cost-optimal with an admissible heuristic", "lmcut", false, &run_astar},
  };
  return entries;
}

const SearchEntry* find_search(std::string_view name) {
  const auto& all = search_registry();
  auto it = std::find_if(all.begin(), all.end(), [&](const SearchEntry& e) { return e.name == name; });
  return it == all.end() ? nullptr : &*it;
}

const HeuristicEntry* find_heuristic(std::string_view name) {
  const auto& all = heuristic_registry();
  auto it = std::find_if(all.begin(), all.end(), [&](const HeuristicEntry& e) { return e.name == name; });
  return it == all.end() ? nullptr : &*it;
}

std::vector<std::string> search_names() {
  std::vector<std::string> out;
  for (const auto& e : search_registry()) out.emplace_back(e.name);
  return out;
}

std::vector<std::string> heuristic_names() {
  std::vector<std::string> out;
  for (const auto& e : heuristic_registry()) out.emplace_back(e.name);
  return out;
}

std::string spelled_list(const std::vector<std::string>& names, std::string_view last) {
  std::string out;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (k) out += k + 1 == names.size() ? " " + std::string(last) + " " : ", ";
    out += names[k];
  }
  return out;
}

}  // namespace explica::planner
