#include <fmt/core.h>

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/stage_adapters/problem_progress.hpp"
#include "stages/solve.hpp"

namespace explica::pipelines {

StageKind solve_stage_kind() {
  StageKind k;
  k.name = "solve";
  k.version = 3;  // 2: bounded by default; a plan stopped at a limit names it (search.limit); ff is FF 2.3's (goal agenda, added-goal deletion, loop cutting); 3: astar searches the relevant part of the task and LM-cut keeps tied supporters (other optimal plans, fewer expansions)
  k.summary = "plan every problem (FF, GBFS or A*), one worker per core, output in input order";
  k.inputs = {{"problems", "Problem"}};
  k.output_type = "Plan";
  k.sharding = StageSharding::input_records("problems");  // a deterministic search per problem
  k.parameters = search_parameters();
  k.parameters.push_back(boolean_parameter("public_goal", "false", "plan for the human's goal G instead of G'"));
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::SolveParameters s;
    s.search = p.get<std::string>("search");
    s.heuristic = p.optional<std::string>("heuristic").value_or("");
    s.limits = search_limits(p);
    s.techniques = ff_techniques(p);
    s.threads = p.get<unsigned>("threads");
    s.public_goal = p.get<bool>("public_goal");
    p.finish();
    const Endpoint& in = run.input("problems");
    auto source = open_source<formats::Problem>(in);
    ProblemProgress progress("solve", expected_records(in));
    ProblemProgressSource announced(*source, progress);
    PlanOutcomeSink sink(open_sink<formats::Plan>(run.output, run.header_parameters), progress);
    stages::solve(announced, sink, s);
    fmt::print(stderr, "[solve] {} problems, {} unsolved (within the limits)\n", progress.done(), progress.unsolved());
  };
  return k;
}

}  // namespace explica::pipelines
