// The candidates stage's adapter: K distinct plans per problem from explica's own searches
// (stages/candidates.hpp has the attempts, the output and what the set is biased towards).
#include <fmt/core.h>


#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/stage_adapters/problem_progress.hpp"
#include "planner/search/registry.hpp"
#include "stages/candidates.hpp"

namespace explica::pipelines {

namespace {
// "ff,gbfs,astar": every search of the planner's registry, the default.
std::string all_searches() {
  std::string out;
  for (const auto& s : planner::search_names()) out += (out.empty() ? "" : ",") + s;
  return out;
}
}  // namespace

StageKind candidates_stage_kind() {
  StageKind k;
  k.name = "candidates";
  k.version = 3;  // 2: every search call bounded by default; candidates.searches records the attempts; ff is FF 2.3's (goal agenda, added-goal deletion, loop cutting); 3: astar searches the relevant part of the task and LM-cut keeps tied supporters
  k.summary =
      "K distinct valid plans per problem (FF, GBFS, A*, seeded tie-breaking, detours), deduplicated, each with its "
      "search and cost; biased towards near-optimal plans of the searches' styles and detours of one kind";
  k.inputs = {{"problems", "Problem"}};
  k.output_type = "Plan";
  k.sharding = StageSharding::input_records("problems");  // a search per problem
  k.parameters = {
      integer_parameter("count", 1, 1000, "4", "K: distinct plans wanted per problem (fewer when the attempts run out)"),
      choice_list_parameter("searches", {}, planner::search_names(), all_searches(),
                            "the searches, in the order each round tries them"),
      boolean_parameter("detours", "true",
                        "from round 1 on, also a plan made longer by an intermediate subgoal (a seeded atom) first"),
      integer_parameter("attempts", 1, 10000, "16", "search calls per problem at most (each detour counts one)"),
      seed_parameter("1", "seed of the tie-breaking permutations and the detours' subgoals, per problem_id"),
  };
  // Each search call bounded (a search stopping at a limit is skipped for that problem, with a
  // warning naming the problem, the search and the limit): stages/candidates.hpp.
  for (auto& spec : search_limit_parameters(kCandidateSearchLimits, "per search call")) k.parameters.push_back(spec);
  k.parameters.push_back(threads_parameter("0", "workers (0 = one per core; the same bytes for any count)", true));
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::CandidatesParameters s;
    s.count = p.get<unsigned>("count");
    const std::string searches = p.get<std::string>("searches");
    s.searches.clear();
    for (std::size_t start = 0; start <= searches.size();) {
      auto comma = searches.find(',', start);
      if (comma == std::string::npos) comma = searches.size();
      s.searches.push_back(searches.substr(start, comma - start));
      start = comma + 1;
    }
    s.detours = p.get<bool>("detours");
    s.attempts = p.get<unsigned>("attempts");
    s.seed = p.get<std::uint64_t>("seed");
    s.limits = search_limits(p);
    s.threads = p.get<unsigned>("threads");
    p.finish();
    const Endpoint& in = run.input("problems");
    auto source = open_source<formats::Problem>(in);
    ProblemProgress progress("candidates", expected_records(in));
    ProblemProgressSource announced(*source, progress);
    auto sink = open_sink<formats::Plan>(run.output, run.header_parameters);
    stages::CandidatesSummary summary;
    try {
      summary = stages::candidates(announced, *sink, s, [&](const stages::CandidateSet& set, const stages::CandidatesSummary&) {
        bool solved = false;
        for (const auto& plan : set.plans) solved = solved || plan.status == "solved";
        progress.finished(solved, set.warnings);
      });
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(e.what());
    } catch (const std::runtime_error& e) {
      throw cli::InputError(std::string("candidates: ") + e.what());
    }
    fmt::print(stderr,
               "[candidates] {} plans for {} problems ({} with fewer than {}, {} unsolved within the limits; {} "
               "searches skipped at a limit)\n",
               summary.plans, summary.problems, summary.short_sets, s.count, summary.unsolved, summary.limited);
  };
  return k;
}

}  // namespace explica::pipelines
