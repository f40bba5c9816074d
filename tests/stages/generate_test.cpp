// The generate stage: streams of problems by domain, reproducible by seed, extended by count.
#include <gtest/gtest.h>

#include "formats/binary_codec.hpp"
#include "formats/memory_stream.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/generate.hpp"
#include "stages/rover/rover_solver.hpp"

namespace explica::stages {
namespace {

std::vector<formats::Problem> run(const GenerateParameters& parameters) {
  formats::VectorSink<formats::Problem> sink;
  generate(sink, parameters);
  EXPECT_TRUE(sink.closed);
  return sink.records;
}

std::string bytes_of(const std::vector<formats::Problem>& problems) {
  std::string all, one;
  for (const auto& p : problems) {
    formats::encode_record(p, one);
    all += one;
  }
  return all;
}

TEST(GenerateStage, SameSeedSameBytesAndLongerStreamsExtendShorterOnes) {
  GenerateParameters parameters;
  parameters.count = 12;
  parameters.seed = 77;
  const auto a = run(parameters), b = run(parameters);
  EXPECT_EQ(bytes_of(a), bytes_of(b));
  parameters.count = 5;
  const auto prefix = run(parameters);
  EXPECT_EQ(bytes_of(prefix), bytes_of({a.begin(), a.begin() + 5}));
  parameters.first_index = 5;
  parameters.count = 7;
  EXPECT_EQ(bytes_of(run(parameters)), bytes_of({a.begin() + 5, a.end()}));
  parameters.seed = 78;
  EXPECT_NE(bytes_of(run(parameters)), bytes_of({a.begin() + 5, a.end()}));
}

TEST(GenerateStage, RoverProblemsParseAndTheirOptimalPlansValidateWithThePlanner) {
  GenerateParameters parameters;
  parameters.count = 6;
  parameters.rover.max_hidden = 4;
  for (const auto& problem : run(parameters)) {
    SCOPED_TRACE(problem.problem_id);
    EXPECT_EQ(problem.domain_name, "rover");
    const auto task = planner::load_task(problem.domain_pddl, "domain.pddl", problem.problem_pddl, "problem.pddl");
    const auto layout = rover::layout_of(problem);
    const auto plan = rover::optimal_plan(layout, rover::RoverGoal::full_goal);
    ASSERT_TRUE(plan);
    const auto validation = planner::validate_plan(task, *plan);
    EXPECT_TRUE(validation.valid) << validation.reason;
    // A plan for G only leaves exactly the hidden goals unmet: G' = G + hidden goals.
    const auto public_plan = rover::optimal_plan(layout, rover::RoverGoal::public_goal);
    const auto partial = planner::validate_plan(task, *public_plan);
    for (const auto& unmet : partial.unmet_goals)
      EXPECT_NE(std::find(problem.hidden_goal.begin(), problem.hidden_goal.end(), unmet), problem.hidden_goal.end()) << unmet;
  }
}

TEST(GenerateStage, BlocksProblemsParse) {
  GenerateParameters parameters;
  parameters.domain = "blocks";
  parameters.count = 4;
  for (const auto& problem : run(parameters)) {
    EXPECT_EQ(problem.domain_name, "heavy-blocks");
    EXPECT_NO_THROW(planner::load_task(problem.domain_pddl, "domain.pddl", problem.problem_pddl, "problem.pddl"));
  }
}

TEST(GenerateStage, RejectsUnknownDomainsAndBadParameters) {
  GenerateParameters parameters;
  parameters.domain = "elevators";
  formats::VectorSink<formats::Problem> sink;
  EXPECT_THROW(generate(sink, parameters), std::invalid_argument);
  parameters.domain = "rover";
  parameters.rover.width = 2;
  EXPECT_THROW(generate(sink, parameters), std::invalid_argument);
  EXPECT_FALSE(sink.closed);
}

}  // namespace
}  // namespace explica::stages
