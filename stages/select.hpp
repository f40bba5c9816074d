#pragma once
// The select stage (paper §IV.B, Fig. 4): Score records of candidate plans in, one Selection per
// candidate set and method out:
//   expd    EXPD-SELECT: the candidate with the highest predicted θ (by = theta) or β (by = beta)
//   oracle  ORACLE-SELECT: the highest ground truth θ* (β*) — the upper bound; every candidate
//           must carry θ*, β* (score the plans with a labeler), else an error naming the plan
//   rand    RAND-SELECT: a uniform draw, seeded per set: mt19937_64(derived_seed(seed,
//           hash64(candidate_set))) and portable uniform_below over the candidates sorted by
//           plan_id, so the draw depends on neither the arrival order nor the library
// Ties (expd, oracle): the shorter plan, then the lower cost, then the smaller plan_id.
// NaN values (a measure undefined) rank below every number.
//
// Input order: the candidates of a set arrive contiguously (what score emits for problems
// generated set by set).  The stage streams set by set; a set that reappears after another
// set began is an error (std::invalid_argument), as is a Score with an empty candidate_set.
// Output per set: for each `by` in order, expd then oracle; then rand (once: it ignores `by`).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"

namespace explica::stages {

// The plan a method chose from one candidate set, with what the experiment compares.
struct Selection {
  static constexpr std::string_view type_name = "Selection";
  static constexpr std::uint32_t schema_version = 1;
  std::string candidate_set;
  std::string method;               // "expd", "oracle", "rand"
  std::string by;                   // "theta" or "beta" (expd, oracle); "" for rand
  std::string plan_id;              // the chosen plan
  std::uint64_t candidates = 0;     // size of the set
  std::uint64_t seed = 0;           // rand's seed for this set (0 for the others)
  double theta = formats::kUndefined;       // the chosen plan's predicted θ, β
  double beta = formats::kUndefined;
  double theta_true = formats::kUndefined;  // and its ground truth θ*, β*
  double beta_true = formats::kUndefined;
  std::uint64_t plan_length = 0;
  double plan_cost = 0;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("candidate_set", self.candidate_set);
    v("method", self.method);
    v("by", self.by);
    v("plan_id", self.plan_id);
    v("candidates", self.candidates);
    v("seed", self.seed);
    v("theta", self.theta);
    v("beta", self.beta);
    v("theta_true", self.theta_true);
    v("beta_true", self.beta_true);
    v("plan_length", self.plan_length);
    v("plan_cost", self.plan_cost);
  }
};

struct SelectParameters {
  std::vector<std::string> by = {"theta"};                  // each "theta" or "beta"
  std::vector<std::string> methods = {"expd", "oracle", "rand"};
  std::uint64_t seed = 1;
};

// Throws std::invalid_argument for bad parameters or input (see above).  Closes `out`.
void select(formats::RecordSource<formats::Score>& scores, formats::RecordSink<Selection>& out,
            const SelectParameters& parameters);

// The selections of one candidate set (candidates in any order, at least one).
std::vector<Selection> select_from_set(const std::vector<formats::Score>& candidates,
                                       const SelectParameters& parameters);

}  // namespace explica::stages
