// State packing (issue 17): every reachable state of small tasks survives pack/unpack and gets
// its own registry id, the at-most-one groups really shrink blocks states, a state breaking a
// group is refused, and A* over the packed registry and bucket open list expands exactly what a
// plain A* (priority queue of (f, h, insertion) and a map of unpacked states) expands.
#include <gtest/gtest.h>

#include <deque>
#include <map>
#include <queue>
#include <stdexcept>

#include "planner/heuristics/lm_cut.hpp"
#include "planner/planner.hpp"
#include "planner/relevance.hpp"
#include "planner/search/astar_memory.hpp"
#include "planner/state_packer.hpp"
#include "planner/state_registry.hpp"
#include "planner/successor_generator.hpp"
#include "planner/validator.hpp"
#include "planner_test_support.hpp"

namespace explica::planner {
namespace {

using testing::load_ipc;

// The states reachable from the initial state, breadth-first: all of them, or the first `cap`.
std::vector<State> reachable_states(const Task& task, std::size_t cap) {
  std::vector<State> states{task.initial_state()};
  std::map<std::vector<std::uint64_t>, bool> seen{{states[0].words(), true}};
  SuccessorGenerator successors(task);
  std::vector<OperatorId> ops;
  for (std::size_t i = 0; i < states.size() && states.size() < cap; ++i) {
    successors.applicable(states[i], ops);
    for (OperatorId o : ops) {
      State next = task.successor(o, states[i]);
      if (seen.emplace(next.words(), true).second) states.push_back(std::move(next));
    }
  }
  return states;
}

struct TaskCase {
  std::string dir, file;
  std::size_t max_states = 0;  // 0: every reachable state
};

class PackedTasks : public ::testing::TestWithParam<TaskCase> {};

TEST_P(PackedTasks, EveryReachableStateRoundTripsAndGetsItsOwnId) {
  Task task = load_ipc(GetParam().dir, GetParam().file);
  const std::size_t cap = GetParam().max_states ? GetParam().max_states : std::size_t{1} << 30;
  const auto states = reachable_states(task, cap);
  if (!GetParam().max_states) {
    ASSERT_LT(states.size(), cap);
  }
  auto packer = std::make_shared<const StatePacker>(task);
  ASSERT_LE(packer->num_bits(), task.num_facts());
  StateRegistry registry(packer);
  std::vector<std::uint64_t> buf(packer->num_words());
  State back;
  for (std::size_t i = 0; i < states.size(); ++i) {
    packer->pack(states[i], buf.data());
    packer->unpack(buf.data(), back);
    ASSERT_EQ(back, states[i]) << "state " << i;
    bool inserted = false;
    ASSERT_EQ(registry.insert(states[i], inserted), static_cast<StateId>(i));
    ASSERT_TRUE(inserted);
  }
  for (std::size_t i = 0; i < states.size(); ++i) {
    bool inserted = true;
    ASSERT_EQ(registry.insert(states[i], inserted), static_cast<StateId>(i));
    ASSERT_FALSE(inserted);
    ASSERT_EQ(registry.get(static_cast<StateId>(i)), states[i]);
  }
  EXPECT_EQ(registry.size(), states.size());
}

INSTANTIATE_TEST_SUITE_P(Ipc, PackedTasks,
                         // All 866 states of blocks 5-0, 256 of gripper 1, 9 of tiny-negprec; rovers 1 and
                         // elevators 1 reach far more, of which the first 20,000.
                         ::testing::Values(TaskCase{"blocks", "probBLOCKS-5-0.pddl"}, TaskCase{"gripper", "prob01.pddl"},
                                           TaskCase{"tiny-negprec", "p01.pddl"}, TaskCase{"rovers", "p01.pddl", 20000},
                                           TaskCase{"elevators-opt08-strips", "p01.pddl", 20000}),
                         [](const auto& case_info) {
                           std::string n = case_info.param.dir + "_" + case_info.param.file;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(StatePacker, BlocksStatesTakeFewerBitsThanFacts) {
  // Blocks 10-0 has 131 facts (three words a state at one bit each); as "what is block b on"
  // variables (on ..., on the table, or held) they fit one word, as in Fast Downward.
  Task task = load_ipc("blocks", "probBLOCKS-10-0.pddl");
  StatePacker packer(task);
  EXPECT_EQ(task.num_facts(), 131u);
  EXPECT_LT(packer.num_bits(), 64u);
  EXPECT_EQ(packer.num_words(), 1u);
}

TEST(StatePacker, RefusesAStateThatBreaksAGroup) {
  Task task = load_ipc("blocks", "probBLOCKS-4-0.pddl");
  StatePacker packer(task);
  std::size_t v = 0;
  while (v < packer.num_variables() && packer.variable_facts(v).size() < 2) ++v;
  ASSERT_LT(v, packer.num_variables()) << "blocks has at-most-one groups";
  State s(task.num_facts());
  s.set(packer.variable_facts(v)[0]);
  s.set(packer.variable_facts(v)[1]);
  std::vector<std::uint64_t> buf(packer.num_words());
  EXPECT_THROW(packer.pack(s, buf.data()), std::logic_error);
}

TEST(StatePacker, PerFactLayoutKeepsAnyState) {
  StatePacker packer = StatePacker::per_fact(130);
  State s(130), back;
  for (FactId f : {0, 5, 63, 64, 127, 129}) s.set(f);
  std::vector<std::uint64_t> buf(packer.num_words());
  packer.pack(s, buf.data());
  packer.unpack(buf.data(), back);
  EXPECT_EQ(back, s);
}

// Plain A*: what planner::astar did before packing, for comparison; with `relevant`, on the
// relevant part of the task as planner::astar searches it (planner/relevance.hpp).
struct PlainResult {
  std::vector<OperatorId> plan;
  std::uint64_t expansions = 0, evaluations = 0, generated = 0;
};

PlainResult plain_astar(const Task& task, Evaluator& evaluator, const Relevance* relevant = nullptr) {
  struct Node {
    std::int64_t parent = -1, g = 0, h = 0;
    OperatorId via = kNoOperator;
    bool closed = false, dead = false;
  };
  struct Entry {
    std::int64_t f, h;
    std::uint64_t seq;
    std::int64_t id, g;
    bool operator>(const Entry& o) const { return std::tie(f, h, seq) > std::tie(o.f, o.h, o.seq); }
  };
  PlainResult out;
  std::map<std::vector<std::uint64_t>, std::int64_t> ids;
  std::vector<State> states;
  std::vector<Node> nodes;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  SuccessorGenerator successors(task);
  std::vector<OperatorId> ops;
  std::uint64_t seq = 0;
  auto evaluate = [&](const State& s) {
    Evaluation e;
    EvaluationContext ctx{task, s};
    evaluator.evaluate(ctx, e);
    ++out.evaluations;
    return e.value;
  };
  states.push_back(task.initial_state());
  if (relevant) relevant->project(states[0]);
  ids[states[0].words()] = 0;
  nodes.push_back({-1, 0, evaluate(states[0])});
  open.push({nodes[0].h, nodes[0].h, seq++, 0, 0});
  while (!open.empty()) {
    Entry top = open.top();
    open.pop();
    if (nodes[top.id].closed || nodes[top.id].g != top.g) continue;
    if (task.is_goal(states[top.id])) {
      for (std::int64_t n = top.id; nodes[n].via != kNoOperator; n = nodes[n].parent) out.plan.push_back(nodes[n].via);
      std::reverse(out.plan.begin(), out.plan.end());
      return out;
    }
    nodes[top.id].closed = true;
    ++out.expansions;
    successors.applicable(states[top.id], ops);
    for (OperatorId o : ops) {
      if (relevant && !relevant->operators[static_cast<std::size_t>(o)]) continue;
      State next = task.successor(o, states[top.id]);
      if (relevant) relevant->project(next);
      ++out.generated;
      const std::int64_t g = nodes[top.id].g + task.op(o).cost;
      auto [it, fresh] = ids.emplace(next.words(), static_cast<std::int64_t>(nodes.size()));
      if (fresh) {
        const std::int64_t h = evaluate(next);
        nodes.push_back({top.id, g, h, o, false, h >= kInfiniteCost});
        states.push_back(std::move(next));
      } else if (nodes[it->second].dead || g >= nodes[it->second].g) {
        continue;
      }
      Node& n = nodes[it->second];
      if (n.dead) continue;
      n = {top.id, g, n.h, o, false, false};
      open.push({g + n.h, n.h, seq++, it->second, g});
    }
  }
  return out;
}

class SameSearch : public ::testing::TestWithParam<TaskCase> {};

TEST_P(SameSearch, AstarExpandsWhatPlainAstarExpands) {
  Task task = load_ipc(GetParam().dir, GetParam().file);
  LmCutEvaluator reference_h(task), packed_h(task);
  const Relevance relevant = relevance(task);
  const PlainResult expected = plain_astar(task, reference_h, &relevant);
  AstarMemory memory;
  const SearchResult r = astar(task, packed_h, {}, memory);
  ASSERT_EQ(r.status, SearchStatus::solved);
  EXPECT_EQ(r.plan, expected.plan);
  EXPECT_EQ(r.counters.expansions, expected.expansions);
  EXPECT_EQ(r.counters.evaluations, expected.evaluations);
  EXPECT_EQ(r.counters.generated, expected.generated);
  EXPECT_EQ(memory.states, expected.evaluations);  // every registered state is evaluated once
  EXPECT_GT(memory.registry_bytes, 0u);
}

// The relevant part (planner/relevance.hpp) on rovers p05 is Fast Downward's: its translator keeps
// 111 of the 144 operators; the communicate_* operators whose only change is a data point the goal
// does not ask for are dropped.  Searching it gives the optimal cost the whole task has.
TEST(Relevance, RoversKeepsFastDownwardsOperatorsAndTheOptimalCost) {
  Task task = load_ipc("rovers", "p05.pddl");
  const Relevance relevant = relevance(task);
  EXPECT_EQ(task.num_operators(), 144u);
  EXPECT_EQ(relevant.relevant_operators, 111u);
  for (std::size_t o = 0; o < task.num_operators(); ++o) {
    if (!relevant.operators[o]) {
      EXPECT_EQ(task.op(static_cast<OperatorId>(o)).name.rfind("(communicate_", 0), 0u);
    }
  }
  Task small = load_ipc("rovers", "p03.pddl");
  const Relevance small_relevant = relevance(small);
  ASSERT_FALSE(small_relevant.everything());
  LmCutEvaluator whole_h(small), pruned_h(small);
  const PlainResult whole = plain_astar(small, whole_h);
  const SearchResult pruned = astar(small, pruned_h);
  ASSERT_EQ(pruned.status, SearchStatus::solved);
  EXPECT_EQ(pruned.cost, static_cast<std::int64_t>(whole.plan.size()));  // unit costs
  EXPECT_LE(pruned.counters.evaluations, whole.evaluations);
  EXPECT_TRUE(validate_plan(small, operator_names(small, pruned.plan)).valid);
}

// LM-cut keeps an operator's supporter when another precondition only ties it (Fast Downward's
// update_h_max_supporter): blocks 12-0's initial h is then FD's 22 (the first costliest
// precondition gave 21, and A* 2.8x FD's expansions).
TEST(LmCutTieBreaking, BlocksTwelveInitialHIsFastDownwards) {
  Task task = load_ipc("blocks", "probBLOCKS-12-0.pddl");
  LmCut h(task);
  EXPECT_EQ(h.value(task.initial_state(), nullptr), 22);
}

INSTANTIATE_TEST_SUITE_P(Ipc, SameSearch,
                         ::testing::Values(TaskCase{"blocks", "probBLOCKS-6-0.pddl"}, TaskCase{"gripper", "prob02.pddl"},
                                           TaskCase{"rovers", "p03.pddl"}, TaskCase{"elevators-opt08-strips", "p01.pddl"},
                                           TaskCase{"tiny-negprec", "p01.pddl"}),
                         [](const auto& case_info) {
                           std::string n = case_info.param.dir + "_" + case_info.param.file;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
}  // namespace explica::planner
