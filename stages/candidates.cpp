// K distinct candidate plans per problem from explica's own searches (candidates.hpp has the rules).
#include "stages/candidates.hpp"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>

#include "planner/planner.hpp"
#include "planner/validator.hpp"
#include "stages/label_panel.hpp"  // identity_hash
#include "stages/ordered_parallel_map.hpp"
#include "stages/portable_random.hpp"
#include "stages/solve.hpp"

namespace explica::stages {
namespace {

struct Attempt {
  std::string label;                 // what Plan.planner records
  planner::SearchResult result;      // plan in the ids of the task it ran on
  std::vector<std::string> actions;  // the plan as names (empty unless solved)
};

void add_counters(planner::SearchCounters& to, const planner::SearchCounters& from) {
  to.expansions += from.expansions;
  to.evaluations += from.evaluations;
  to.generated += from.generated;
}

Attempt run_search(const planner::Task& task, const std::string& search, const planner::SearchLimits& limits,
                   std::string label) {
  planner::PlannerConfig config;
  config.search = search;
  config.limits = limits;
  Attempt a;
  a.label = label.empty() ? config.name() : config.name() + " " + label;
  a.result = planner::solve_task(task, config);
  if (a.result.status == planner::SearchStatus::solved) a.actions = planner::operator_names(task, a.result.plan);
  return a;
}

// An intermediate subgoal first, then the goal (candidates.hpp): FF for both legs.
Attempt run_detour(const planner::Task& task, std::mt19937_64& rng, const planner::SearchLimits& limits) {
  Attempt a;
  a.label = "detour";
  const planner::State init = task.initial_state();
  std::vector<char> in_goal(task.num_facts(), 0), added(task.num_facts(), 0);
  for (auto g : task.goal().facts) in_goal[static_cast<std::size_t>(g)] = 1;
  for (const auto& op : task.operators())
    for (auto f : op.add) added[static_cast<std::size_t>(f)] = 1;
  std::vector<planner::FactId> away;
  for (std::size_t f = 0; f < task.num_facts(); ++f)
    if (added[f] && !in_goal[f] && !init.test(static_cast<planner::FactId>(f))) away.push_back(static_cast<planner::FactId>(f));
  if (away.empty()) {
    a.result.status = planner::SearchStatus::unsolvable;
    return a;
  }
  const planner::FactId subgoal = away[static_cast<std::size_t>(uniform_below(rng, away.size()))];
  a.label = "detour " + task.fact_name(subgoal) + " + ff";
  planner::Goal goal;
  goal.facts = {subgoal};
  const Attempt first = run_search(task.with_goal(goal), "ff", limits, "");
  a.result.counters = first.result.counters;
  if (first.result.status != planner::SearchStatus::solved) {
    a.result.status = first.result.status;
    return a;
  }
  const auto states = planner::simulate(task, first.result.plan);
  const planner::Task from_there = task.with_initial_state(states.back());
  const Attempt second = run_search(from_there, "ff", limits, "");
  add_counters(a.result.counters, second.result.counters);
  a.result.status = second.result.status;
  if (second.result.status != planner::SearchStatus::solved) return a;
  a.actions = first.actions;
  a.actions.insert(a.actions.end(), second.actions.begin(), second.actions.end());
  return a;
}

}  // namespace

CandidateSet candidate_set(const formats::Problem& problem, const CandidatesParameters& parameters) {
  const planner::Task task = load_problem_task(problem);
  CandidateSet set;
  std::vector<formats::Plan>& out = set.plans;
  std::set<std::string> limited;  // searches (configuration names) that stopped at a limit here
  std::string first_status, log;
  unsigned spent = 0;
  const std::uint64_t identity = identity_hash(problem.problem_id);
  // `search`: the configuration the attempt ran ("ff" for a detour), skipped from now on when it
  // stopped at a limit.
  auto keep = [&](const Attempt& a, const std::string& search) {
    ++spent;
    if (first_status.empty()) first_status = planner::to_string(a.result.status);
    std::string outcome;
    if (a.result.status == planner::SearchStatus::limit) {
      outcome = "limit " + limit_setting(a.result, parameters.limits);
      if (limited.insert(search).second)
        set.warnings.push_back("problem " + problem.problem_id + ": " + a.label + " stopped at " +
                               limit_setting(a.result, parameters.limits) + "; " + search +
                               " skipped for the rest of this problem");
    } else if (a.result.status != planner::SearchStatus::solved) {
      outcome = planner::to_string(a.result.status);
    } else if (auto found = std::find_if(out.begin(), out.end(), [&](const formats::Plan& p) { return p.actions == a.actions; });
               found != out.end()) {
      outcome = "duplicate of plan " + std::to_string(found - out.begin() + 1);
    } else if (const auto validation = planner::validate_plan(task, a.actions); !validation.valid) {
      outcome = "invalid (" + validation.reason + ")";
    } else {
      formats::Plan plan;
      plan.plan_id = problem.problem_id + "/c" + std::to_string(out.size() + 1);
      plan.problem = problem;
      plan.planner = a.label;
      plan.status = "solved";
      plan.actions = a.actions;
      plan.cost = static_cast<double>(validation.cost);
      plan.statistics.expansions = a.result.counters.expansions;
      plan.statistics.evaluations = a.result.counters.evaluations;
      plan.statistics.generated = a.result.counters.generated;
      out.push_back(std::move(plan));
      outcome = "plan " + std::to_string(out.size());
    }
    log += a.label + ": " + outcome + "\n";
  };
  auto done = [&] { return out.size() >= parameters.count || spent >= parameters.attempts; };
  auto config_name = [](const std::string& search) {
    planner::PlannerConfig c;
    c.search = search;
    return c.name();
  };
  // Round 0: the searches as they are.  Then rounds of seeded tie-breaking and a detour, until K
  // plans or the attempts are spent; a round that finds nothing new still spends its attempts.
  // A search that stopped at a limit is not tried again on this problem.
  for (std::uint64_t round = 0; !done(); ++round) {
    bool tried = false;
    for (std::size_t s = 0; s < parameters.searches.size() && !done(); ++s) {
      const std::string name = config_name(parameters.searches[s]);
      if (limited.count(name)) continue;
      tried = true;
      if (round == 0) {
        keep(run_search(task, parameters.searches[s], parameters.limits, ""), name);
        continue;
      }
      std::mt19937_64 rng(derived_seed(parameters.seed, identity + round * parameters.searches.size() + s));
      std::vector<planner::OperatorId> order(task.num_operators());
      for (std::size_t o = 0; o < order.size(); ++o) order[o] = static_cast<planner::OperatorId>(o);
      portable_shuffle(order, rng);
      keep(run_search(task.with_operator_order(order), parameters.searches[s], parameters.limits,
                      "tie=" + std::to_string(round)),
           name);
    }
    if (round > 0 && parameters.detours && !done() && !limited.count("ff")) {
      tried = true;
      std::mt19937_64 rng(derived_seed(parameters.seed ^ 0xde70u, identity + round));
      keep(run_detour(task, rng, parameters.limits), "ff");
    }
    if (!tried && round > 0) break;  // every search stopped at a limit (or none was given)
  }
  for (auto& plan : out) {
    plan.problem.attributes.push_back({"candidate_set", problem.problem_id});
    plan.problem.attributes.push_back({std::string(kCandidateSearchesAttribute), log});
  }
  if (out.empty()) {
    formats::Plan none;
    none.plan_id = problem.problem_id + "/c0";
    none.problem = problem;
    none.planner = "candidates";
    none.status = first_status.empty() ? "unsolvable" : first_status;
    none.problem.attributes.push_back({std::string(kCandidateSearchesAttribute), log});
    out.push_back(std::move(none));
  }
  return set;
}

std::vector<formats::Plan> candidate_plans(const formats::Problem& problem, const CandidatesParameters& parameters) {
  return candidate_set(problem, parameters).plans;
}

CandidatesSummary candidates(formats::RecordSource<formats::Problem>& problems, formats::RecordSink<formats::Plan>& out,
                             const CandidatesParameters& parameters, const CandidateSetDone& on_done) {
  if (parameters.count == 0) throw std::invalid_argument("candidates: count must be at least 1");
  for (const auto& s : parameters.searches)
    if (!planner::find_search(s))
      throw std::invalid_argument("candidates: unknown search '" + s + "' (" +
                                  planner::spelled_list(planner::search_names()) + ")");
  if (parameters.searches.empty() && !parameters.detours)
    throw std::invalid_argument("candidates: no search and no detours: nothing would make a plan");
  using Set = CandidateSet;
  class FlatteningSink final : public formats::RecordSink<Set> {
   public:
    FlatteningSink(formats::RecordSink<formats::Plan>& out, const CandidatesParameters& p, CandidatesSummary& summary,
                   const CandidateSetDone& on_done)
        : out_(out), parameters_(p), summary_(summary), on_done_(on_done) {}
    void put(const Set& set) override {
      ++summary_.problems;
      std::uint64_t solved = 0;
      for (const auto& plan : set.plans) {
        out_.put(plan);
        solved += plan.status == "solved";
      }
      summary_.plans += solved;
      if (solved == 0) ++summary_.unsolved;
      if (solved < parameters_.count) ++summary_.short_sets;
      summary_.limited += set.warnings.size();
      if (on_done_) on_done_(set, summary_);
    }
    void close() override { out_.close(); }

   private:
    formats::RecordSink<formats::Plan>& out_;
    const CandidatesParameters& parameters_;
    CandidatesSummary& summary_;
    const CandidateSetDone& on_done_;
  };
  CandidatesSummary summary;
  FlatteningSink flattened(out, parameters, summary, on_done);
  ordered_parallel_map(problems, flattened, parameters.threads,
                       [&](const formats::Problem& problem) { return candidate_set(problem, parameters); });
  out.close();
  return summary;
}

}  // namespace explica::stages
