// Finds at-most-one fact groups of a grounded task and packs states into them (see the header).
#include "planner/state_packer.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

namespace explica::planner {

namespace {

// Depth-first growth of one group; see the header for the rule.
class GroupFinder {
 public:
  explicit GroupFinder(const Task& task) : task_(task), in_group_(task.num_facts(), 0), in_init_(task.num_facts(), 0) {
    achievers_.resize(task.num_facts());
    pre_del_.resize(task.num_operators());
    for (std::size_t o = 0; o < task.num_operators(); ++o) {
      const Operator& op = task.op(static_cast<OperatorId>(o));
      for (FactId f : op.add) achievers_[static_cast<std::size_t>(f)].push_back(static_cast<OperatorId>(o));
      std::set_intersection(op.pre.begin(), op.pre.end(), op.del.begin(), op.del.end(), std::back_inserter(pre_del_[o]));
    }
    for_each_fact(task.initial_state(), [&](FactId f) { in_init_[static_cast<std::size_t>(f)] = 1; });
  }

  // The group grown from `seed`, or empty when none was proven within the budget.
  std::vector<FactId> grow(FactId seed) {
    group_.assign(1, seed);
    in_group_[static_cast<std::size_t>(seed)] = 1;
    init_count_ = in_init_[static_cast<std::size_t>(seed)];
    budget_ = 256;
    const bool ok = search();
    for (FactId f : group_) in_group_[static_cast<std::size_t>(f)] = 0;
    if (!ok) return {};
    std::vector<FactId> out = group_;
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  enum class Check { ok, broken, fixable };
  // Whether every achiever of a group fact keeps "at most one"; on `fixable`, `repair` lists the
  // facts of which one must join the group.
  Check check(std::vector<FactId>& repair) const {
    for (FactId p : group_)
      for (OperatorId o : achievers_[static_cast<std::size_t>(p)]) {
        const Operator& op = task_.op(o);
        int added = 0;
        for (FactId a : op.add) added += in_group_[static_cast<std::size_t>(a)];
        if (added > 1) return Check::broken;
        if (std::binary_search(op.pre.begin(), op.pre.end(), p)) continue;
        bool removes = false;
        for (FactId q : pre_del_[static_cast<std::size_t>(o)]) removes = removes || in_group_[static_cast<std::size_t>(q)];
        if (removes) continue;
        repair.clear();
        for (FactId q : pre_del_[static_cast<std::size_t>(o)])
          if (!(init_count_ && in_init_[static_cast<std::size_t>(q)])) repair.push_back(q);
        return repair.empty() ? Check::broken : Check::fixable;
      }
    return Check::ok;
  }

  bool search() {
    if (budget_-- <= 0) return false;
    std::vector<FactId> repair;
    switch (check(repair)) {
      case Check::ok: return true;
      case Check::broken: return false;
      case Check::fixable: break;
    }
    for (FactId q : repair) {
      group_.push_back(q);
      in_group_[static_cast<std::size_t>(q)] = 1;
      init_count_ += in_init_[static_cast<std::size_t>(q)];
      if (search()) return true;
      init_count_ -= in_init_[static_cast<std::size_t>(q)];
      in_group_[static_cast<std::size_t>(q)] = 0;
      group_.pop_back();
      if (budget_ <= 0) return false;
    }
    return false;
  }

  const Task& task_;
  std::vector<std::vector<OperatorId>> achievers_;
  std::vector<std::vector<FactId>> pre_del_;  // per operator: facts it requires and deletes
  std::vector<char> in_group_, in_init_;
  std::vector<FactId> group_;
  int init_count_ = 0;
  int budget_ = 0;
};

}  // namespace

std::vector<std::vector<FactId>> find_at_most_one_groups(const Task& task) {
  GroupFinder finder(task);
  std::vector<char> covered(task.num_facts(), 0);
  std::vector<std::vector<FactId>> groups;
  for (std::size_t f = 0; f < task.num_facts(); ++f) {
    if (covered[f]) continue;
    std::vector<FactId> g = finder.grow(static_cast<FactId>(f));
    if (g.size() < 2) continue;
    for (FactId x : g) covered[static_cast<std::size_t>(x)] = 1;
    groups.push_back(std::move(g));
  }
  return groups;
}

StatePacker::StatePacker(const Task& task) : num_facts_(task.num_facts()) {
  const auto groups = find_at_most_one_groups(task);
  // Cover: repeatedly the group with most uncovered facts (first found on ties).
  std::vector<char> covered(num_facts_, 0);
  for (;;) {
    std::size_t best = groups.size(), best_count = 1;
    for (std::size_t i = 0; i < groups.size(); ++i) {
      std::size_t n = 0;
      for (FactId f : groups[i]) n += covered[static_cast<std::size_t>(f)] ? 0 : 1;
      if (n > best_count) best = i, best_count = n;
    }
    if (best == groups.size()) break;
    Variable v;
    for (FactId f : groups[best])
      if (!covered[static_cast<std::size_t>(f)]) {
        v.facts.push_back(f);
        covered[static_cast<std::size_t>(f)] = 1;
      }
    vars_.push_back(std::move(v));
  }
  for (std::size_t f = 0; f < num_facts_; ++f)
    if (!covered[f]) vars_.push_back(Variable{{static_cast<FactId>(f)}});
  lay_out();
}

StatePacker StatePacker::per_fact(std::size_t num_facts) {
  StatePacker p;
  p.num_facts_ = num_facts;
  p.num_bits_ = num_facts;
  p.num_words_ = std::max<std::size_t>(1, (num_facts + 63) / 64);
  p.identity_ = true;
  for (std::size_t f = 0; f < num_facts; ++f)
    p.vars_.push_back(Variable{{static_cast<FactId>(f)}, static_cast<std::uint32_t>(f / 64),
                               static_cast<std::uint32_t>(f % 64), 1});
  return p;
}

void StatePacker::lay_out() {
  // Widest variables first, each into the first word with room (first-fit decreasing).
  std::stable_sort(vars_.begin(), vars_.end(),
                   [](const Variable& a, const Variable& b) { return a.facts.size() > b.facts.size(); });
  std::vector<std::uint32_t> used;
  num_bits_ = 0;
  for (Variable& v : vars_) {
    const auto bits = static_cast<std::uint32_t>(std::bit_width(v.facts.size()));
    num_bits_ += bits;
    std::size_t w = 0;
    while (w < used.size() && used[w] + bits > 64) ++w;
    if (w == used.size()) used.push_back(0);
    v.word = static_cast<std::uint32_t>(w);
    v.shift = used[w];
    v.mask = bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
    used[w] += bits;
  }
  num_words_ = std::max<std::size_t>(1, used.size());
}

void StatePacker::pack(const State& s, std::uint64_t* out) const {
  if (identity_) {
    std::memset(out, 0, num_words_ * 8);
    if (s.num_words()) std::memcpy(out, s.words().data(), s.num_words() * 8);
    return;
  }
  std::memset(out, 0, num_words_ * 8);
  for (const Variable& v : vars_) {
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < v.facts.size(); ++i)
      if (s.test(v.facts[i])) {
        if (value) throw std::logic_error("state packer: two facts of an at-most-one group hold in one state");
        value = i + 1;
      }
    out[v.word] |= value << v.shift;
  }
}

void StatePacker::unpack(const std::uint64_t* in, State& out) const {
  auto& words = out.words();
  const std::size_t n = (num_facts_ + 63) / 64;
  if (identity_) {
    words.assign(in, in + n);
    return;
  }
  words.assign(n, 0);
  for (const Variable& v : vars_) {
    const std::uint64_t value = (in[v.word] >> v.shift) & v.mask;
    if (value) out.set(v.facts[value - 1]);
  }
}

}  // namespace explica::planner
