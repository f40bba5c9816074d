#include "planner/successor_generator.hpp"

#include <algorithm>
#include <bit>

namespace explica::planner {

SuccessorGenerator::SuccessorGenerator(const Task& task) : task_(task), by_fact_(task.num_facts()) {
  std::vector<std::size_t> uses(task.num_facts(), 0);
  for (const auto& op : task.operators())
    for (FactId f : op.pre) ++uses[static_cast<std::size_t>(f)];
  for (OperatorId o = 0; o < static_cast<OperatorId>(task.num_operators()); ++o) {
    const auto& pre = task.op(o).pre;
    if (pre.empty()) {
      always_checked_.push_back(o);
      continue;
    }
    FactId rarest = *std::min_element(pre.begin(), pre.end(), [&](FactId a, FactId b) {
      return uses[static_cast<std::size_t>(a)] < uses[static_cast<std::size_t>(b)];
    });
    by_fact_[static_cast<std::size_t>(rarest)].push_back(o);
  }
}

void SuccessorGenerator::applicable(const State& s, std::vector<OperatorId>& out) const {
  out.clear();
  for (OperatorId o : always_checked_)
    if (task_.applicable(o, s)) out.push_back(o);
  const auto& words = s.words();
  for (std::size_t w = 0; w < words.size(); ++w) {
    std::uint64_t bits = words[w];
    while (bits) {
      std::size_t f = w * 64 + static_cast<std::size_t>(std::countr_zero(bits));
      bits &= bits - 1;
      for (OperatorId o : by_fact_[f])
        if (task_.applicable(o, s)) out.push_back(o);
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace explica::planner
