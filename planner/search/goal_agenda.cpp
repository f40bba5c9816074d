// The goal agenda of goal_agenda.hpp: False sets, the ≤_h test per ordered pair of goals, the
// transitive closure, and the entries by degree.
#include "planner/search/goal_agenda.hpp"

#include <algorithm>
#include <cstdint>

namespace explica::planner {

namespace {

// Per fact: the operators adding it, deleting it, and needing it.
struct FactIndex {
  std::vector<std::vector<OperatorId>> adders, deleters, users;
  explicit FactIndex(const Task& task)
      : adders(task.num_facts()), deleters(task.num_facts()), users(task.num_facts()) {
    for (OperatorId o = 0; o < static_cast<OperatorId>(task.num_operators()); ++o) {
      const Operator& op = task.op(o);
      for (FactId f : op.add) adders[static_cast<std::size_t>(f)].push_back(o);
      for (FactId f : op.del) deleters[static_cast<std::size_t>(f)].push_back(o);
      for (FactId f : op.pre) users[static_cast<std::size_t>(f)].push_back(o);
    }
  }
};

// False(g): the facts deleted by every achiever of g (none when g has no achiever).
std::vector<FactId> false_set(const Task& task, const FactIndex& index, FactId g) {
  const auto& adders = index.adders[static_cast<std::size_t>(g)];
  if (adders.empty()) return {};
  std::vector<FactId> common = task.op(adders.front()).del;  // ascending
  for (std::size_t k = 1; k < adders.size() && !common.empty(); ++k) {
    const auto& del = task.op(adders[k]).del;
    std::vector<FactId> both;
    std::set_intersection(common.begin(), common.end(), del.begin(), del.end(), std::back_inserter(both));
    common.swap(both);
  }
  return common;
}

// The operators ≤_h forbids while g is to stay true: those deleting g and those needing a fact of False(g).
void mark_unusable(const FactIndex& index, FactId g, const std::vector<FactId>& false_of_g, std::vector<char>& usable,
                   std::vector<OperatorId>& marked) {
  auto forbid = [&](OperatorId o) {
    if (!usable[static_cast<std::size_t>(o)]) return;
    usable[static_cast<std::size_t>(o)] = 0;
    marked.push_back(o);
  };
  for (OperatorId o : index.deleters[static_cast<std::size_t>(g)]) forbid(o);
  for (FactId f : false_of_g)
    for (OperatorId o : index.users[static_cast<std::size_t>(f)]) forbid(o);
}

// FF's one-step look-back: some usable achiever of g whose every precondition has a usable achiever.
bool possibly_achievable(const Task& task, const FactIndex& index, FactId g, const std::vector<char>& usable) {
  auto has_usable_adder = [&](FactId f) {
    const auto& adders = index.adders[static_cast<std::size_t>(f)];
    return std::any_of(adders.begin(), adders.end(), [&](OperatorId o) { return usable[static_cast<std::size_t>(o)] != 0; });
  };
  for (OperatorId o : index.adders[static_cast<std::size_t>(g)]) {
    if (!usable[static_cast<std::size_t>(o)]) continue;
    const auto& pre = task.op(o).pre;
    if (std::all_of(pre.begin(), pre.end(), has_usable_adder)) return true;
  }
  return false;
}

}  // namespace

std::vector<std::vector<char>> reasonable_orderings(const Task& task, const Goal& goal) {
  const std::size_t n = goal.facts.size();
  const FactIndex index(task);
  std::vector<std::vector<char>> before(n, std::vector<char>(n, 0));
  std::vector<char> usable(task.num_operators(), 1);
  std::vector<OperatorId> marked;
  for (std::size_t i = 0; i < n; ++i) {
    const FactId g = goal.facts[i];
    marked.clear();
    mark_unusable(index, g, false_set(task, index, g), usable, marked);
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) before[j][i] = !possibly_achievable(task, index, goal.facts[j], usable);
    for (OperatorId o : marked) usable[static_cast<std::size_t>(o)] = 1;
  }
  return before;
}

std::vector<std::vector<FactId>> goal_agenda(const Task& task, const Goal& goal) {
  const std::size_t n = goal.facts.size();
  if (n == 0) return {};
  std::vector<std::vector<char>> before = reasonable_orderings(task, goal);
  for (std::size_t k = 0; k < n; ++k)  // transitive closure (Warshall, k the intermediate goal)
    for (std::size_t i = 0; i < n; ++i)
      if (before[i][k])
        for (std::size_t j = 0; j < n; ++j)
          if (before[k][j]) before[i][j] = 1;
  std::vector<std::int64_t> degree(n, 0), hits(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j && before[i][j]) {
        --degree[i];
        ++degree[j];
        ++hits[i];
        ++hits[j];
      }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n; ++i)
    if (hits[i]) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return degree[a] < degree[b]; });
  const std::size_t ordered = order.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!hits[i]) order.push_back(i);
  std::vector<std::vector<FactId>> entries;
  for (std::size_t k = 0; k < n; ++k) {
    const bool starts_entry = k == 0 || k == ordered || (k < ordered && degree[order[k]] != degree[order[k - 1]]);
    if (starts_entry) entries.emplace_back();
    entries.back().push_back(goal.facts[order[k]]);
  }
  return entries;
}

}  // namespace explica::planner
