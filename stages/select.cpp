#include "stages/select.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include "formats/content_hash.hpp"
#include "stages/portable_random.hpp"

namespace explica::stages {
namespace {

// a ranks above b: higher value (NaN lowest), then shorter, cheaper, smaller plan_id.
bool ranks_above(const formats::Score& a, double va, const formats::Score& b, double vb) {
  const bool a_nan = std::isnan(va), b_nan = std::isnan(vb);
  if (a_nan != b_nan) return b_nan;
  if (!a_nan && va != vb) return va > vb;
  if (a.plan_length != b.plan_length) return a.plan_length < b.plan_length;
  if (a.plan_cost != b.plan_cost) return a.plan_cost < b.plan_cost;
  return a.plan_id < b.plan_id;
}

double value_of(const formats::Score& s, const std::string& by, bool truth) {
  if (by == "theta") return truth ? s.theta_true : s.theta;
  return truth ? s.beta_true : s.beta;
}

Selection selection_of(const formats::Score& s, const std::string& method, const std::string& by, std::size_t n) {
  Selection out;
  out.candidate_set = s.candidate_set;
  out.method = method;
  out.by = by;
  out.plan_id = s.plan_id;
  out.candidates = n;
  out.theta = s.theta;
  out.beta = s.beta;
  out.theta_true = s.theta_true;
  out.beta_true = s.beta_true;
  out.plan_length = s.plan_length;
  out.plan_cost = s.plan_cost;
  return out;
}

const formats::Score& best_by(const std::vector<formats::Score>& c, const std::string& by, bool truth) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < c.size(); ++i)
    if (ranks_above(c[i], value_of(c[i], by, truth), c[best], value_of(c[best], by, truth))) best = i;
  return c[best];
}

void check(const SelectParameters& p) {
  if (p.methods.empty()) throw std::invalid_argument("select needs at least one method (expd, oracle, rand)");
  for (const auto& m : p.methods)
    if (m != "expd" && m != "oracle" && m != "rand")
      throw std::invalid_argument("unknown selection method '" + m + "' (expected expd, oracle or rand)");
  for (const auto& b : p.by)
    if (b != "theta" && b != "beta") throw std::invalid_argument("by must be theta or beta, not '" + b + "'");
  const bool needs_by = std::find_if(p.methods.begin(), p.methods.end(), [](auto& m) { return m != "rand"; }) !=
                        p.methods.end();
  if (needs_by && p.by.empty()) throw std::invalid_argument("expd and oracle need by = theta and/or beta");
}

bool wants(const SelectParameters& p, const char* method) {
  return std::find(p.methods.begin(), p.methods.end(), method) != p.methods.end();
}

}  // namespace

std::vector<Selection> select_from_set(const std::vector<formats::Score>& candidates,
                                       const SelectParameters& parameters) {
  check(parameters);
  if (candidates.empty()) throw std::invalid_argument("an empty candidate set");
  std::vector<formats::Score> sorted = candidates;
  std::sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.plan_id < b.plan_id; });
  for (std::size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i].plan_id == sorted[i - 1].plan_id)
      throw std::invalid_argument("plan " + sorted[i].plan_id + " appears twice in candidate set " +
                                  sorted[i].candidate_set);
  const std::size_t n = sorted.size();
  std::vector<Selection> out;
  for (const auto& by : parameters.by) {
    if (wants(parameters, "expd")) out.push_back(selection_of(best_by(sorted, by, false), "expd", by, n));
    if (wants(parameters, "oracle")) {
      for (const auto& s : sorted)
        if (std::isnan(value_of(s, by, true)))
          throw std::invalid_argument("plan " + s.plan_id + " has no ground truth " + by +
                                      "* for oracle selection (score plans that carry labels)");
      out.push_back(selection_of(best_by(sorted, by, true), "oracle", by, n));
    }
  }
  if (wants(parameters, "rand")) {
    const std::uint64_t seed = derived_seed(parameters.seed, formats::hash64(sorted.front().candidate_set));
    std::mt19937_64 rng(seed);
    Selection s = selection_of(sorted[static_cast<std::size_t>(uniform_below(rng, n))], "rand", "", n);
    s.seed = seed;
    out.push_back(std::move(s));
  }
  return out;
}

void select(formats::RecordSource<formats::Score>& scores, formats::RecordSink<Selection>& out,
            const SelectParameters& parameters) {
  check(parameters);
  std::set<std::string> finished;
  std::vector<formats::Score> current;
  auto flush = [&] {
    if (current.empty()) return;
    for (const auto& s : select_from_set(current, parameters)) out.put(s);
    finished.insert(current.front().candidate_set);
    current.clear();
  };
  formats::Score score;
  while (scores.next(score)) {
    if (score.candidate_set.empty())
      throw std::invalid_argument("plan " + score.plan_id + " has no candidate_set (its problem lacks the attribute)");
    if (!current.empty() && score.candidate_set != current.front().candidate_set) flush();
    if (current.empty() && finished.count(score.candidate_set))
      throw std::invalid_argument("candidate set " + score.candidate_set + " reappears at plan " + score.plan_id +
                                  " after other sets: the stream must hold each set's candidates contiguously");
    current.push_back(score);
  }
  flush();
  out.close();
}

}  // namespace explica::stages
