// The rover: domain text, simulator, exact solver, the ground-truth labeler on the paper's
// Fig. 2, and the generator's invariants.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "stages/measures/label_measures.hpp"
#include "stages/portable_random.hpp"
#include "stages/rover/rover_generator.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_simulator.hpp"
#include "stages/rover/rover_solver.hpp"

namespace explica::stages::rover {
namespace {

using formats::StepLabel;

bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

// Fig. 2 of the paper, reconstructed from its text (the figure itself is not in the text):
// a 3x3 grid (locations 0-8), the rover at l5, resources at l2 and l4 ("at resource0 l2, at
// resource1 l4"), one storage area at l3, two observation sites: l0 (named in the text) and
// l6 — the only cell that keeps the text's labels true: a site next to l5 (l2, l4, l8) would
// tie COLLECT with OBSERVE at a_0, and l7 would tie STORE with OBSERVE after the load at l4.
// The oscillation l4 -> l1 -> l4 is explained by a hidden goal at l1.
RoverLayout figure_two_layout() {
  RoverLayout layout;
  layout.width = 3;
  layout.height = 3;
  layout.rover = 5;
  layout.resources = {2, 4};
  layout.storage = {3};
  layout.observations = {0, 6};
  layout.hidden = {1};
  layout.check();
  return layout;
}

// The text gives a_1..a_4; the rest is the shortest completion we assumed.
const std::vector<std::string> kFigureTwoPlan = {
    "(nav l5 l4)", "(load l4)", "(nav l4 l1)", "(nav l1 l4)", "(navigate l4 l3)", "(unload l3)",
    "(navigate l3 l0)", "(observe l0)", "(navigate l0 l3)", "(navigate l3 l6)", "(observe l6)"};

StepLabel step(std::vector<std::string> current, std::vector<std::string> next) { return {std::move(current), std::move(next)}; }

TEST(RoverDomain, EmbeddedTextEqualsTheDatasetFile) {
  std::ifstream in(std::string(EXPLICA_SOURCE_DIR) + "/datasets/rover/domain.pddl");
  ASSERT_TRUE(in) << "datasets/rover/domain.pddl missing";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), domain_pddl());
}

TEST(RoverLabeler, FigureTwoWalkThrough) {
  RoverDistanceCache cache;
  const auto labels = label_rover_plan(figure_two_layout(), kFigureTwoPlan, cache);
  const std::string C(kCollect), S(kStore), O(kObserve);
  const std::vector<StepLabel> expected = {
      step({"START"}, {C}),  // "we may infer that the first task should be COLLECT"
      step({C}, {S}),        // nav l5 l4: towards the resource at l4; storage closest afterwards
      step({C}, {S}),        // load l4
      step({O}, {S}),        // nav l4 l1: "explain it as contributing to OBSERVE (at location l0)"
      step({}, {}),          // nav l1 l4: oscillating, inexplicable
      step({S}, {O}),        // nav l4 l3, then the rest as the labeler's rules give it
      step({S}, {O}),        // unload l3
      step({O}, {O}),        // nav l3 l0
      step({O}, {O}),        // observe l0
      step({O}, {}),         // nav l0 l3: towards l6, the last task
      step({O}, {}),         // nav l3 l6
      step({O}, {}),         // observe l6
  };
  ASSERT_EQ(labels.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(labels[i].current, expected[i].current) << "a_" << i;
    EXPECT_EQ(labels[i].next, expected[i].next) << "a_" << i;
  }
  EXPECT_DOUBLE_EQ(measures::explicability(labels), 10.0 / 11.0);
  EXPECT_DOUBLE_EQ(measures::predictability(labels), 8.0 / 12.0);
}

TEST(RoverSolver, FigureTwoPublicDistancesByHand) {
  const auto layout = figure_two_layout();
  const auto states = simulate(layout, kFigureTwoPlan);
  PublicGoalDistances p(layout);
  EXPECT_EQ(p(states[0]), 9);   // l5-l4 load l4-l3 unload l3-l0 observe l0-l3-l6 observe
  EXPECT_EQ(p(states[2]), 7);
  EXPECT_EQ(p(states[3]), 6);   // the detour via l1 costs nothing towards G
  EXPECT_EQ(p(states[4]), 7);
  EXPECT_EQ(p(states.back()), 0);
  EXPECT_TRUE(full_goal_reached(layout, states.back()));
}

TEST(RoverSolver, OptimalPlansAreValidAndAsLongAsTheTableSays) {
  RoverProblemGenerator generator({}, 7);
  for (std::uint64_t k = 0; k < 20; ++k) {
    const auto layout = generator.layout(k);
    PublicGoalDistances p(layout);
    const auto plan = optimal_plan(layout, RoverGoal::public_goal);
    ASSERT_TRUE(plan);
    const auto states = simulate(layout, *plan);
    EXPECT_TRUE(public_goal_reached(layout, states.back()));
    EXPECT_EQ(static_cast<int>(plan->size()), p(states[0])) << "problem " << k;
    // Along an optimal plan P falls by exactly one per action.
    for (std::size_t i = 1; i < states.size(); ++i) EXPECT_EQ(p(states[i]), p(states[i - 1]) - 1);
    const auto full = optimal_plan(layout, RoverGoal::full_goal);
    ASSERT_TRUE(full);
    EXPECT_TRUE(full_goal_reached(layout, simulate(layout, *full).back()));
    EXPECT_GE(full->size(), plan->size());
  }
}

TEST(RoverSolver, CacheSharesTablesBetweenProblemsWithTheSamePublicLayout) {
  RoverGeneratorParameters parameters;
  parameters.variants_per_layout = 4;
  RoverProblemGenerator generator(parameters, 3);
  RoverDistanceCache cache;
  for (std::uint64_t k = 0; k < 8; ++k) {
    const auto layout = generator.layout(k);
    label_rover_plan(layout, *optimal_plan(layout, RoverGoal::full_goal), cache);
  }
  EXPECT_EQ(cache.layouts_cached(), 2u);
  EXPECT_EQ(cache.misses(), 2u);
  EXPECT_EQ(cache.hits(), 6u);
}

TEST(RoverLabeler, OptimalPlanForTheKnownGoalIsFullyExplicable) {
  RoverProblemGenerator generator({}, 11);
  RoverDistanceCache cache;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const auto layout = generator.layout(k);
    const auto labels = label_rover_plan(layout, *optimal_plan(layout, RoverGoal::public_goal), cache);
    // Every action of an optimal plan for G brings G nearer, so only a navigate whose closest
    // approached targets tie between two tasks can stay unlabeled.
    const auto plan = *optimal_plan(layout, RoverGoal::public_goal);
    for (std::size_t i = 1; i < labels.size(); ++i)
      if (labels[i].current.empty()) {
        EXPECT_EQ(plan[i - 1].rfind("(navigate", 0), 0u) << plan[i - 1];
      }
    EXPECT_GT(measures::explicability(labels), 0.7) << "problem " << k;
    EXPECT_EQ(labels.back().next, std::vector<std::string>{}) << "the last task has no next task";
  }
}

TEST(RoverSimulator, RejectsInapplicableActionsNamingTheStep) {
  const auto layout = figure_two_layout();
  auto error_of = [&](std::vector<std::string> plan) {
    try {
      simulate(layout, plan);
    } catch (const RoverPlanError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of({"(navigate l5 l3)"}), "step 1: (navigate l5 l3) does not apply: l5 and l3 are not adjacent");
  EXPECT_EQ(error_of({"(navigate l5 l4)", "(unload l4)"}),
            "step 2: (unload l4) does not apply: l4 is not a storage area");
  EXPECT_EQ(error_of({"(load l5)"}), "step 1: (load l5) does not apply: no resource lies at l5");
  EXPECT_EQ(error_of({"(navigate l4 l3)"}), "step 1: (navigate l4 l3) does not apply: the rover is at l5, not at l4");
  EXPECT_EQ(error_of({"(navigate l5 l4)", "(load l4)", "(navigate l4 l3)", "(unload l3)", "(navigate l3 l4)",
                      "(navigate l4 l3)", "(unload l3)"}),
            "step 7: (unload l3) does not apply: the storage area at l3 is not empty");
  EXPECT_EQ(error_of({"(fly l5 l4)"}), "step 1: '(fly l5 l4)': unknown rover action 'fly'");
  EXPECT_EQ(error_of({"(navigate l5 l9)"}), "step 1: '(navigate l5 l9)': unknown location 'l9'");
  EXPECT_EQ(error_of({"(NAVIGATE L5 L4)"}), "no error");
}

TEST(RoverSimulator, RenamedCellsKeepTheGeometry) {
  auto layout = figure_two_layout();
  for (int c = 0; c < 9; ++c) layout.cell_names.push_back("cell-" + std::string(1, char('a' + (c * 5) % 9)));
  layout.check();
  RoverDistanceCache cache;
  std::vector<std::string> renamed;
  for (const auto& text : kFigureTwoPlan) renamed.push_back(action_text(layout, parse_action(figure_two_layout(), text)));
  EXPECT_EQ(label_rover_plan(layout, renamed, cache).size(), kFigureTwoPlan.size() + 1);
  EXPECT_EQ(layout_from_json(layout_to_json(layout)).cell_names, layout.cell_names);
}

TEST(RoverGenerator, InvariantsOverManyProblems) {
  RoverGeneratorParameters parameters;
  parameters.max_hidden = 6;  // 1 + 3 + 3 + 3 + 6 = 16 cells: the 4x4 grid can be full
  RoverProblemGenerator generator(parameters, 2017);
  const int count = sanitized() ? 40 : 300;
  std::set<int> hidden_counts;
  for (int k = 0; k < count; ++k) {
    const auto problem = generator.problem(static_cast<std::uint64_t>(k));
    const auto layout = layout_of(problem);
    std::set<int> cells{layout.rover};
    for (const auto* list : {&layout.resources, &layout.storage, &layout.observations, &layout.hidden})
      cells.insert(list->begin(), list->end());
    EXPECT_EQ(cells.size(), 1 + layout.resources.size() + layout.storage.size() + layout.observations.size() +
                                layout.hidden.size())
        << "positions must be distinct";
    EXPECT_GE(layout.resources.size(), layout.storage.size());
    EXPECT_LE(layout.resources.size(), 3u);
    EXPECT_GE(layout.storage.size(), 1u);
    EXPECT_LE(layout.storage.size(), 3u);
    EXPECT_GE(layout.observations.size(), 1u);
    EXPECT_LE(layout.observations.size(), 3u);
    EXPECT_GE(layout.hidden.size(), 1u);
    EXPECT_LE(layout.hidden.size(), 6u);
    hidden_counts.insert(static_cast<int>(layout.hidden.size()));
    EXPECT_EQ(problem.public_goal, public_goal_atoms(layout));
    EXPECT_EQ(problem.hidden_goal, hidden_goal_atoms(layout));
    EXPECT_NE(problem.problem_pddl.find("(visited " + layout.cell_name(layout.hidden[0]) + ")"), std::string::npos);
    // Solvable: G from the table, G' by search (the search is the slow part; sample it).
    PublicGoalDistances p(layout);
    EXPECT_GT(p(initial_state(layout)), 0);
    if (k % 10 == 0) {
      const auto plan = optimal_plan(layout, RoverGoal::full_goal);
      ASSERT_TRUE(plan) << problem.problem_id;
      EXPECT_TRUE(full_goal_reached(layout, simulate(layout, *plan).back()));
    }
  }
  EXPECT_EQ(hidden_counts.size(), 6u) << "every hidden-goal count 1..6 occurs";
}

TEST(RoverGenerator, DeterministicByIndexAndSeed) {
  RoverProblemGenerator a({}, 5), b({}, 5), c({}, 6);
  EXPECT_EQ(layout_to_json(a.layout(17)), layout_to_json(b.layout(17)));
  EXPECT_NE(layout_to_json(a.layout(17)), layout_to_json(c.layout(17)));
  EXPECT_EQ(a.problem(3).problem_pddl, b.problem(3).problem_pddl);
  EXPECT_EQ(a.problem(3).problem_id, "rover-5-000003");
}

TEST(RoverGenerator, PortableDrawsGiveFixedNumbers) {
  // mt19937_64 is specified bit for bit and the draws are written by hand, so these numbers
  // (and with them every generated corpus) must not change with the standard library.
  std::mt19937_64 rng(42);
  std::vector<std::uint64_t> draws;
  for (int k = 0; k < 8; ++k) draws.push_back(uniform_below(rng, 10));
  EXPECT_EQ(draws, (std::vector<std::uint64_t>{6, 4, 0, 2, 1, 8, 6, 4}));
  EXPECT_EQ(layout_to_json(RoverProblemGenerator({}, 1).layout(0)), R"({"width":4,"height":4,"rover":12,"resources":[11,9,4],"storage":[15,3,8],"observations":[0,1,6],"hidden":[7,2,14],"cell_names":["l0","l1","l2","l3","l4","l5","l6","l7","l8","l9","l10","l11","l12","l13","l14","l15"]})");
}

TEST(RoverGenerator, VariantsShareThePublicLayout) {
  RoverGeneratorParameters parameters;
  parameters.variants_per_layout = 5;
  RoverProblemGenerator generator(parameters, 9);
  const auto first = generator.problem(5), last = generator.problem(9), other = generator.problem(10);
  EXPECT_EQ(layout_of(first).public_key(), layout_of(last).public_key());
  EXPECT_EQ(first.group_id, last.group_id);
  EXPECT_EQ(first.public_goal, last.public_goal);
  EXPECT_NE(first.group_id, other.group_id);
}

TEST(RoverGenerator, RejectsGridsTooSmall) {
  RoverGeneratorParameters parameters;
  parameters.max_hidden = 7;
  EXPECT_THROW(RoverProblemGenerator(parameters, 1), std::invalid_argument);
  parameters.max_hidden = 0;
  parameters.min_hidden = 1;
  EXPECT_THROW(RoverProblemGenerator(parameters, 1), std::invalid_argument);
}

}  // namespace
}  // namespace explica::stages::rover
