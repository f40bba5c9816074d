// rename_objects (planner/task.hpp): the grounded task of a problem whose objects are another
// grounded problem's, renamed.  Checks that `renamed` is a renaming atom by atom, then rewrites
// every printed name through the object map and rebuilds the name indexes; the fact and operator
// structure (ids, preconditions, effects, costs, initial state, goal) is copied as it is.
#include <algorithm>
#include <string_view>
#include <unordered_map>

#include "planner/task.hpp"

namespace explica::planner {
namespace {

using NameMap = std::unordered_map<std::string_view, std::string_view>;  // old object name -> new

std::string_view renamed_name(std::string_view name, const NameMap& map) {
  const auto it = map.find(name);
  return it == map.end() ? name : it->second;
}

bool same_atom(const GroundAtom& old_atom, const GroundAtom& new_atom, const NameMap& map) {
  if (old_atom.predicate != new_atom.predicate || old_atom.args.size() != new_atom.args.size()) return false;
  for (std::size_t k = 0; k < old_atom.args.size(); ++k)
    if (renamed_name(old_atom.args[k], map) != new_atom.args[k]) return false;
  return true;
}

// A printed atom or operator, "(head a b)" or "(not (head a b))", with every argument renamed.
// Heads (the word after an opening parenthesis) are predicate, action or keyword names: kept.
std::string rename_printed(std::string_view text, const NameMap& map) {
  std::string out;
  out.reserve(text.size() + 8);
  bool head = false;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '(' || c == ')' || c == ' ') {
      out.push_back(c);
      head = c == '(';
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && text[j] != '(' && text[j] != ')' && text[j] != ' ') ++j;
    const std::string_view word = text.substr(i, j - i);
    out.append(head ? word : renamed_name(word, map));
    head = false;
    i = j;
  }
  return out;
}

// The map from task.problem()'s object names to `renamed`'s, or nullopt when `renamed` is not a
// renaming of it.  The views point into both problems, which outlive the map.
std::optional<NameMap> object_map(const Problem& old_problem, const Problem& renamed, const Domain& domain) {
  if (old_problem.objects.size() != renamed.objects.size() || old_problem.init.size() != renamed.init.size() ||
      old_problem.goal.size() != renamed.goal.size() ||
      old_problem.function_values.size() != renamed.function_values.size() ||
      old_problem.minimize_total_cost != renamed.minimize_total_cost || old_problem.domain_name != renamed.domain_name)
    return std::nullopt;
  NameMap map;
  map.reserve(old_problem.objects.size());
  for (std::size_t i = 0; i < old_problem.objects.size(); ++i) {
    const TypedName& o = old_problem.objects[i];
    const TypedName& n = renamed.objects[i];
    if (o.type != n.type) return std::nullopt;
    if (o.name == n.name) continue;
    // Actions name constants: a renamed constant would change what they mean.
    for (const auto& c : domain.constants)
      if (c.name == o.name || c.name == n.name) return std::nullopt;
    map.emplace(o.name, n.name);
  }
  for (std::size_t k = 0; k < old_problem.init.size(); ++k)
    if (!same_atom(old_problem.init[k], renamed.init[k], map)) return std::nullopt;
  for (std::size_t k = 0; k < old_problem.goal.size(); ++k)
    if (old_problem.goal[k].negated != renamed.goal[k].negated ||
        !same_atom(old_problem.goal[k].atom, renamed.goal[k].atom, map))
      return std::nullopt;
  for (const auto& [function, value] : old_problem.function_values) {
    const auto it = renamed.function_values.find(rename_printed(function, map));
    if (it == renamed.function_values.end() || it->second != value) return std::nullopt;
  }
  return map;
}

}  // namespace

std::optional<Task> rename_objects(const Task& task, std::shared_ptr<const Problem> renamed) {
  const auto map = object_map(task.problem(), *renamed, task.domain());
  if (!map) return std::nullopt;
  Task t;
  t.fact_names_.reserve(task.fact_names_.size());
  t.fact_index_.reserve(task.fact_names_.size());
  for (const auto& name : task.fact_names_) {
    t.fact_names_.push_back(rename_printed(name, *map));
    t.fact_index_.emplace(t.fact_names_.back(), static_cast<FactId>(t.fact_names_.size() - 1));
  }
  t.static_facts_.reserve(task.static_facts_.size());
  for (const auto& name : task.static_facts_) t.static_facts_.push_back(rename_printed(name, *map));
  std::sort(t.static_facts_.begin(), t.static_facts_.end());
  t.static_index_.reserve(t.static_facts_.size());
  t.static_index_.insert(t.static_facts_.begin(), t.static_facts_.end());
  t.operators_ = task.operators_;
  t.operator_index_.reserve(t.operators_.size());
  for (std::size_t o = 0; o < t.operators_.size(); ++o) {
    t.operators_[o].name = rename_printed(t.operators_[o].name, *map);
    t.operator_index_.emplace(t.operators_[o].name, static_cast<OperatorId>(o));
  }
  t.init_ = task.init_;
  t.goal_ = task.goal_;
  for (auto& atom : t.goal_.impossible_atoms) atom = rename_printed(atom, *map);
  t.unit_cost_ = task.unit_cost_;
  t.domain_name_ = task.domain_name_;
  t.problem_name_ = renamed->name;
  t.domain_ = task.domain_;
  // What grounding gives: the domain's warnings, then the problem's (grounding adds none).
  t.warnings_ = task.domain_->warnings;
  t.warnings_.insert(t.warnings_.end(), renamed->warnings.begin(), renamed->warnings.end());
  t.problem_ = std::move(renamed);
  return t;
}

}  // namespace explica::planner
