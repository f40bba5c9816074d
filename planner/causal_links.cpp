// Causal links of a sequential plan by last achiever, and the goal atoms each step serves
// (causal_links.hpp has the decisions).
#include "planner/causal_links.hpp"

#include <algorithm>
#include <unordered_map>

namespace explica::planner {

CausalStructure causal_structure(const Task& task, const std::vector<OperatorId>& plan, const Goal& goal) {
  CausalStructure out;
  const std::size_t n = plan.size();
  out.needs.resize(n);
  out.supports.resize(n);
  out.goals.resize(n);

  State holds = task.initial_state();
  std::vector<std::size_t> last_adder(task.num_facts(), CausalLink::kInitialState);
  const auto add_link = [&](std::size_t producer, std::size_t consumer, FactId fact) {
    const std::size_t index = out.links.size();
    out.links.push_back({producer, consumer, fact});
    if (producer != CausalLink::kInitialState) out.supports[producer].push_back(index);
    if (consumer != CausalLink::kGoal) out.needs[consumer].push_back(index);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Operator& op = task.op(plan[i]);
    for (FactId f : op.pre)
      if (holds.test(f)) add_link(last_adder[static_cast<std::size_t>(f)], i, f);
    for (FactId f : op.del) holds.reset(f);
    for (FactId f : op.add) {
      holds.set(f);
      last_adder[static_cast<std::size_t>(f)] = i;
    }
  }
  std::vector<FactId> goal_facts = goal.facts;
  std::sort(goal_facts.begin(), goal_facts.end());
  for (FactId g : goal_facts) {
    if (!holds.test(g)) continue;
    const std::size_t producer = last_adder[static_cast<std::size_t>(g)];
    add_link(producer, CausalLink::kGoal, g);
    if (producer == CausalLink::kInitialState) out.goals_from_initial_state.push_back(g);
  }

  // Backwards: a step's goals are those of the steps (and goal links) its effects feed, one link
  // further.  Shortest distance wins; on a tie the earlier achiever, so the result is one value.
  for (std::size_t j = n; j-- > 0;) {
    std::unordered_map<FactId, GoalSupport> best;
    const auto offer = [&](GoalSupport s) {
      auto [it, fresh] = best.try_emplace(s.goal, s);
      if (!fresh && (s.distance < it->second.distance ||
                     (s.distance == it->second.distance && s.via < it->second.via)))
        it->second = s;
    };
    for (std::size_t index : out.supports[j]) {
      const CausalLink& link = out.links[index];
      if (link.consumer == CausalLink::kGoal) {
        offer({link.fact, 1, j});
      } else {
        for (const GoalSupport& s : out.goals[link.consumer]) offer({s.goal, s.distance + 1, s.via});
      }
    }
    auto& goals = out.goals[j];
    goals.reserve(best.size());
    for (const auto& [fact, support] : best) goals.push_back(support);
    std::sort(goals.begin(), goals.end(), [](const GoalSupport& a, const GoalSupport& b) { return a.goal < b.goal; });
  }
  return out;
}

}  // namespace explica::planner
