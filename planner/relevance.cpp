// Relevance analysis (relevance.hpp): a backward fixpoint from the goal over facts and operators.
#include "planner/relevance.hpp"

#include <algorithm>

namespace explica::planner {

Relevance relevance(const Task& task) {
  Relevance r;
  const std::size_t num_ops = task.num_operators();
  r.operators.assign(num_ops, 0);
  r.fact_mask = State(task.num_facts());
  r.fact_count = task.num_facts();
  std::vector<char> relevant_fact(task.num_facts(), 0);
  // Operators by the facts they change, so that each newly relevant fact wakes only its own.  An
  // add of a fact the operator requires (rovers' communicate_*: (available ?r) deleted and added
  // again) or a delete of one it requires false changes nothing: Fast Downward's translator makes
  // such effects prevail conditions, and so does this.
  std::vector<std::vector<OperatorId>> changers(task.num_facts());
  auto contains = [](const std::vector<FactId>& sorted, FactId f) { return std::binary_search(sorted.begin(), sorted.end(), f); };
  for (std::size_t o = 0; o < num_ops; ++o) {
    const Operator& op = task.op(static_cast<OperatorId>(o));
    for (FactId f : op.add)
      if (!contains(op.pre, f)) changers[static_cast<std::size_t>(f)].push_back(static_cast<OperatorId>(o));
    for (FactId f : op.del)
      if (!contains(op.pre_neg, f)) changers[static_cast<std::size_t>(f)].push_back(static_cast<OperatorId>(o));
  }
  std::vector<FactId> queue;
  auto mark = [&](FactId f) {
    if (relevant_fact[static_cast<std::size_t>(f)]) return;
    relevant_fact[static_cast<std::size_t>(f)] = 1;
    queue.push_back(f);
  };
  for (FactId f : task.goal().facts) mark(f);
  for (FactId f : task.goal().negated) mark(f);
  while (!queue.empty()) {
    const FactId f = queue.back();
    queue.pop_back();
    for (OperatorId o : changers[static_cast<std::size_t>(f)]) {
      if (r.operators[static_cast<std::size_t>(o)]) continue;
      r.operators[static_cast<std::size_t>(o)] = 1;
      ++r.relevant_operators;
      for (FactId p : task.op(o).pre) mark(p);
      for (FactId p : task.op(o).pre_neg) mark(p);
    }
  }
  for (std::size_t f = 0; f < relevant_fact.size(); ++f)
    if (relevant_fact[f]) {
      r.fact_mask.set(static_cast<FactId>(f));
      ++r.relevant_facts;
    }
  return r;
}

}  // namespace explica::planner
