// Heavy blocks: the domain, the simulator, the exact solvers, the simulated human, the
// generator, and the committed paper sets (datasets/blocks) against their recipe and the planner.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "planner/search/search.hpp"
#include "planner/planner.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_labeler.hpp"
#include "stages/blocks/blocks_paper_sets.hpp"
#include "stages/blocks/blocks_solver.hpp"
#include "stages/measures/label_measures.hpp"

namespace explica::stages::blocks {
namespace {

std::string read_text(const std::string& relative) {
  std::ifstream in(std::string(EXPLICA_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The scene of the paper's Fig. 7: a heavy block alone on the table, two light ones stacked.
// Moving the heavy one (2 moves) is what a human expects; lifting light blocks twice is cheaper.
BlocksLayout figure_seven_layout() {
  BlocksLayout layout;
  layout.names = {"a", "b", "c"};
  layout.stacks = {{0}, {2, 1}};  // a; b on c
  layout.heavy = {0};
  layout.tower_height = 3;
  layout.check();
  return layout;
}

planner::Task task_of(const BlocksLayout& layout, const std::string& name) {
  return planner::load_task(domain_pddl(), "domain.pddl", problem_pddl(layout, name), name + ".pddl");
}

TEST(BlocksDomain, EmbeddedTextEqualsTheDatasetFiles) {
  EXPECT_EQ(read_text("datasets/blocks/domain.pddl"), domain_pddl());
}

TEST(BlocksSolver, FigureSevenCostOptimalPlanIsNotTheMostExplicable) {
  const auto layout = figure_seven_layout();
  const auto optimal = cost_optimal_plan(layout);
  ASSERT_TRUE(optimal);
  EXPECT_EQ(optimal->actions, (std::vector<std::string>{"(unstack b c h2)", "(stack b a h1 h2)", "(pick-up c)",
                                                        "(stack c b h2 h3)", "(declare-tower c h3)"}));
  EXPECT_EQ(optimal->cost, 4);
  const auto uniform = uniform_cost_optimal_plan(layout);
  EXPECT_EQ(uniform->actions, (std::vector<std::string>{"(pick-up a)", "(stack a b h2 h3)", "(declare-tower a h3)"}));
  EXPECT_EQ(uniform->cost, 5);
  const auto comparison = compare_plans(layout);
  EXPECT_TRUE(comparison.cost_optimal_is_less_explicable());
  EXPECT_EQ(comparison.uniform_optimal_length, 3u);
}

TEST(BlocksLabeler, SimulatedHumanOnFigureSeven) {
  const auto layout = figure_seven_layout();
  BlocksDistanceCache cache;
  const auto labels = label_blocks_plan(layout, cost_optimal_plan(layout)->actions, cache);
  const std::string bt(kBuildTower);
  // Unstacking b from c undoes a 2-tower: h* rises from 3 to 4, inexplicable; the rest shortens h*.
  const std::vector<std::vector<std::string>> current = {{"START"}, {}, {bt}, {bt}, {bt}, {bt}};
  ASSERT_EQ(labels.size(), current.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(labels[i].current, current[i]) << "a_" << i;
    EXPECT_TRUE(labels[i].next.empty()) << "explicability only: next labels are ∅";
  }
  EXPECT_DOUBLE_EQ(measures::explicability(labels), 0.8);
  const auto uniform = label_blocks_plan(layout, uniform_cost_optimal_plan(layout)->actions, cache);
  EXPECT_DOUBLE_EQ(measures::explicability(uniform), 1.0);
}

TEST(BlocksSimulator, RejectsInapplicableActions) {
  const auto layout = figure_seven_layout();
  auto error_of = [&](std::vector<std::string> plan) {
    try {
      simulate(layout, plan);
    } catch (const BlocksPlanError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of({"(pick-up c)"}), "step 1: (pick-up c) does not apply: c is not clear");
  EXPECT_EQ(error_of({"(pick-up b)"}), "step 1: (pick-up b) does not apply: b is not on the table");
  EXPECT_EQ(error_of({"(pick-up a)", "(unstack b c h2)"}), "step 2: (unstack b c h2) does not apply: the hand is not empty");
  EXPECT_EQ(error_of({"(unstack b c h3)"}), "step 1: (unstack b c h3) does not apply: b is not at level h3");
  EXPECT_EQ(error_of({"(declare-tower b h2)"}), "step 1: (declare-tower b h2) does not apply: h2 is not the tower level");
  EXPECT_EQ(error_of({"(stack a b h1 h3)"}), "step 1: '(stack a b h1 h3)': the second level must follow the first");
  EXPECT_EQ(error_of({"(stack a b h2 h4)"}), "step 1: '(stack a b h2 h4)': unknown level 'h4'");
  EXPECT_EQ(error_of({"(lift a)"}), "step 1: '(lift a)': unknown blocks action 'lift'");
  EXPECT_EQ(error_of({"(PICK-UP A)", "(STACK A B H2 H3)"}), "no error");
}

TEST(BlocksWorld, RenamedBlocksAndLevelsGiveTheSameLabels) {
  // What a name permutation does (stages/permute renames every object, levels included, and
  // the layout attribute token by token): the labels must not change.
  const auto layout = figure_seven_layout();
  BlocksLayout renamed = layout_from_json(layout_to_json(layout));
  renamed.names = {"z", "x", "y"};
  renamed.level_names = {"h3", "h2"};
  renamed.check();
  const auto original = cost_optimal_plan(layout)->actions;
  std::vector<std::string> plan;
  for (const auto& text : original) plan.push_back(action_text(renamed, parse_action(layout, text)));
  EXPECT_EQ(plan[1], "(stack x z h1 h3)");
  BlocksDistanceCache cache;
  const auto a = label_blocks_plan(layout, original, cache);
  const auto b = label_blocks_plan(renamed, plan, cache);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].current, b[i].current);
  EXPECT_EQ(layout_from_json(layout_to_json(renamed)).level_names, renamed.level_names);
  // The renamed problem still parses and the renamed plan still validates.
  const auto task = task_of(renamed, "renamed");
  EXPECT_TRUE(planner::validate_plan(task, plan).valid) << planner::validate_plan(task, plan).reason;
}

TEST(BlocksWorld, OurSemanticsEqualThePlannersOnRandomWalks) {
  BlocksProblemGenerator generator({}, 99);
  for (std::uint64_t k = 0; k < 10; ++k) {
    const auto layout = generator.layout(k);
    const auto task = task_of(layout, "walk");
    std::vector<std::string> walk;
    BlocksState state = initial_state(layout);
    std::uint64_t draw = k * 7919 + 1;
    for (int step = 0; step < 30; ++step) {
      const auto actions = applicable_actions(layout, state);
      // Every action we allow, the planner's task has; the counts agree (declare-tower: one per tower block).
      std::size_t planner_applicable = 0;
      const auto states = planner::simulate(task, planner::validate_plan(task, walk).operators);
      for (std::size_t o = 0; o < task.num_operators(); ++o)
        planner_applicable += task.applicable(static_cast<planner::OperatorId>(o), states.back());
      std::size_t ours = actions.size();
      for (const auto& a : actions)
        if (a.kind == BlocksActionKind::declare_tower) {
          --ours;
          for (int b = 0; b < layout.block_count(); ++b) ours += state.level(b) == layout.tower_height;
        }
      ASSERT_EQ(ours, planner_applicable) << "problem " << k << " after " << walk.size() << " steps";
      draw = draw * 6364136223846793005ull + 1442695040888963407ull;
      const auto& chosen = actions[(draw >> 33) % actions.size()];
      walk.push_back(action_text(layout, chosen));
      state = apply(layout, state, chosen);
      if (state.tower_declared) break;
    }
    const auto validation = planner::validate_plan(task, walk);
    ASSERT_TRUE(validation.reason == "valid" || !validation.unmet_goals.empty()) << validation.reason;
  }
}

TEST(BlocksGenerator, InvariantsAndDeterminism) {
  BlocksGeneratorParameters parameters;
  parameters.min_height = 3;
  parameters.max_height = 5;
  parameters.max_extra_blocks = 1;
  BlocksProblemGenerator generator(parameters, 5);
  for (std::uint64_t k = 0; k < 30; ++k) {
    const auto layout = generator.layout(k);
    EXPECT_GE(layout.tower_height, 3);
    EXPECT_LE(layout.tower_height, 5);
    for (const auto& stack : layout.stacks) EXPECT_LT(static_cast<int>(stack.size()), layout.tower_height);
    EXPECT_GE(layout.heavy.size(), 1u);
    EXPECT_EQ(layout_to_json(layout), layout_to_json(BlocksProblemGenerator(parameters, 5).layout(k)));
    EXPECT_EQ(layout_to_json(layout_from_json(layout_to_json(layout))), layout_to_json(layout));
    const auto plan = cost_optimal_plan(layout);
    ASSERT_TRUE(plan) << "every generated problem is solvable";
    EXPECT_TRUE(goal_reached(simulate(layout, plan->actions).back()));
  }
  const auto problem = generator.problem(3);
  EXPECT_EQ(problem.problem_id, "blocks-5-000003");
  EXPECT_EQ(layout_to_json(layout_of(problem)), layout_to_json(generator.layout(3)));
  EXPECT_EQ(problem.public_goal, std::vector<std::string>{"(tower-built)"});
}

TEST(BlocksPaperSets, CommittedFilesEqualTheRecipeAndValidate) {
  const auto sets = paper_blocks_sets();
  ASSERT_EQ(sets.size(), 31u);
  const auto manifest = nlohmann::json::parse(read_text("datasets/blocks/manifest.json"));
  const auto& entries = manifest.at("problems");
  ASSERT_EQ(entries.size(), sets.size()) << "re-run: explica datasets write-blocks datasets/blocks";
  int train = 0, train_inexplicable = 0, test = 0;
  std::set<int> test_heights;
  BlocksDistanceCache cache;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const auto& p = sets[k];
    const auto& entry = entries[k];
    SCOPED_TRACE(p.problem_id);
    EXPECT_EQ(entry.at("problem_id"), p.problem_id);
    EXPECT_EQ(entry.at("layout"), nlohmann::json::parse(layout_to_json(p.layout)));
    const std::string pddl = read_text("datasets/blocks/" + entry.at("problem").get<std::string>());
    EXPECT_EQ(pddl, problem_pddl(p.layout, p.problem_id));
    // The committed OPT plan is valid for the planner, with the cost our solver found.
    const auto task = task_of(p.layout, p.problem_id);
    const auto validation = planner::validate_plan(task, p.cost_optimal.actions);
    EXPECT_TRUE(validation.valid) << validation.reason;
    EXPECT_EQ(validation.cost, p.cost_optimal.cost);
    const auto labels = label_blocks_plan(p.layout, p.cost_optimal.actions, cache);
    EXPECT_EQ(measures::explicability(labels) < 1.0, p.comparison.cost_optimal_is_less_explicable());
    if (p.split == "train") {
      ++train;
      EXPECT_EQ(p.layout.tower_height, 3);
      train_inexplicable += p.comparison.cost_optimal_is_less_explicable();
    } else {
      ++test;
      test_heights.insert(p.layout.tower_height);
      EXPECT_TRUE(p.comparison.cost_optimal_is_less_explicable());
    }
  }
  EXPECT_EQ(train, 23);
  EXPECT_EQ(train_inexplicable, 4);
  EXPECT_EQ(test, 8);
  EXPECT_EQ(test_heights, (std::set<int>{3, 4, 5}));
}

TEST(BlocksPaperSets, OptimalCostAgreesWithThePlannersAStar) {
  int checked = 0;
  for (const auto& p : paper_blocks_sets()) {
    if (p.split != "test" && p.generator_index % 4 != 0) continue;  // a sample of the training set
    const auto task = task_of(p.layout, p.problem_id);
    planner::PlannerConfig config;
    config.search = "astar";
    const auto result = planner::solve_task(task, config);
    ASSERT_EQ(result.status, planner::SearchStatus::solved) << p.problem_id;
    EXPECT_EQ(planner::plan_cost(task, result.plan), p.comparison.optimal_cost) << p.problem_id;
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

}  // namespace
}  // namespace explica::stages::blocks
