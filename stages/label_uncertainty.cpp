// Uncertainty and density of plans for active learning (label_uncertainty.hpp).
#include "stages/label_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

#include "stages/parallel_jobs.hpp"
#include "stages/portable_random.hpp"

namespace explica::stages {
namespace {

constexpr double kNegativeInfinity = -std::numeric_limits<double>::infinity();

// The two largest of a running set of values (distinct candidates, possibly equal values).
struct TopTwo {
  double first = kNegativeInfinity, second = kNegativeInfinity;
  void add(double v) {
    if (v > first) {
      second = first;
      first = v;
    } else if (v > second) {
      second = v;
    }
  }
};

// A plan as one sparse vector: attribute id -> summed value, sorted by id, with its norm.
struct PlanVector {
  std::vector<std::pair<std::uint32_t, double>> entries;
  double norm = 0;
};

PlanVector plan_vector(const crf::Dataset& data, std::size_t s, std::vector<std::uint32_t>& ids) {
  data.decode_attributes(s, ids);
  const double* values = data.sequence_value_data(s);
  std::map<std::uint32_t, double> sums;
  for (std::size_t k = 0; k < ids.size(); ++k) sums[ids[k]] += values ? values[k] : 1.0;
  PlanVector v;
  v.entries.assign(sums.begin(), sums.end());
  double squares = 0;
  for (const auto& [id, value] : v.entries) squares += value * value;
  v.norm = std::sqrt(squares);
  return v;
}

double cosine(const PlanVector& a, const PlanVector& b) {
  if (a.norm == 0 || b.norm == 0) return 0;
  double dot = 0;
  auto i = a.entries.begin(), j = b.entries.begin();
  while (i != a.entries.end() && j != b.entries.end()) {
    if (i->first < j->first) ++i;
    else if (j->first < i->first) ++j;
    else dot += (i++)->second * (j++)->second;
  }
  return dot / (a.norm * b.norm);
}

}  // namespace

UncertaintyMeasure parse_uncertainty_measure(std::string_view name) {
  if (name == "entropy") return UncertaintyMeasure::entropy;
  if (name == "least_confidence") return UncertaintyMeasure::least_confidence;
  if (name == "margin") return UncertaintyMeasure::margin;
  throw std::invalid_argument("uncertainty measure '" + std::string(name) +
                              "': entropy, least_confidence or margin");
}

std::string uncertainty_measure_name(UncertaintyMeasure measure) {
  switch (measure) {
    case UncertaintyMeasure::entropy: return "entropy";
    case UncertaintyMeasure::least_confidence: return "least_confidence";
    case UncertaintyMeasure::margin: return "margin";
  }
  return "entropy";
}

std::vector<std::string> uncertainty_measure_names() { return {"entropy", "least_confidence", "margin"}; }

std::pair<double, double> two_best_path_scores(const crf::Model& model, const crf::EncodedSequence& sequence) {
  const std::size_t T = sequence.length();
  if (T == 0) return {0.0, kNegativeInfinity};
  const std::uint32_t L = model.label_count();
  const crf::TransitionTables& tables = model.tables();
  std::vector<double> scores;
  model.state_scores(sequence, scores);
  // best[j] holds the two best scores of paths over items 0..t ending in label j.
  std::vector<TopTwo> best(L), next(L);
  for (std::uint32_t j = 0; j < L; ++j) best[j].first = tables.log_start[j] + scores[j];
  for (std::size_t t = 1; t < T; ++t) {
    for (std::uint32_t j = 0; j < L; ++j) {
      TopTwo top;
      for (std::uint32_t i = 0; i < L; ++i) {
        const double w = tables.log_transition[static_cast<std::size_t>(i) * L + j];
        top.add(best[i].first + w);
        top.add(best[i].second + w);
      }
      const double s = scores[t * L + j];
      next[j] = {top.first + s, top.second + s};
    }
    std::swap(best, next);
  }
  TopTwo top;
  for (std::uint32_t i = 0; i < L; ++i) {
    top.add(best[i].first + tables.log_end[i]);
    top.add(best[i].second + tables.log_end[i]);
  }
  return {top.first, top.second};
}

double sequence_uncertainty(const crf::Model& model, const crf::EncodedSequence& sequence, UncertaintyMeasure measure) {
  const std::size_t T = sequence.length();
  if (T == 0 || model.label_count() == 0) return 0;
  switch (measure) {
    case UncertaintyMeasure::entropy: {
      const std::vector<double> p = model.marginals(sequence);
      const std::uint32_t L = model.label_count();
      double entropy = 0;
      for (std::size_t t = 0; t < T; ++t)
        for (std::uint32_t j = 0; j < L; ++j) {
          const double q = p[t * L + j];
          if (q > 0) entropy -= q * std::log(q);
        }
      return entropy / static_cast<double>(T);
    }
    case UncertaintyMeasure::least_confidence: {
      double best = 0;
      model.tag(sequence, &best);
      return 1 - std::exp(best - model.log_partition(sequence));
    }
    case UncertaintyMeasure::margin: {
      const auto [first, second] = two_best_path_scores(model, sequence);
      const double log_z = model.log_partition(sequence);
      return 1 - (std::exp(first - log_z) - std::exp(second - log_z));
    }
  }
  return 0;
}

std::vector<double> pool_density(const crf::Dataset& data, std::size_t max_reference, std::uint64_t seed) {
  const std::size_t n = data.sequence_count();
  std::vector<PlanVector> vectors(n);
  std::vector<std::uint32_t> ids;
  for (std::size_t s = 0; s < n; ++s) vectors[s] = plan_vector(data, s, ids);
  std::vector<std::uint32_t> reference(n);
  std::iota(reference.begin(), reference.end(), 0u);
  if (max_reference > 0 && n > max_reference) {
    std::mt19937_64 rng(seed);
    portable_shuffle(reference, rng);
    reference.resize(max_reference);
    std::sort(reference.begin(), reference.end());
  }
  std::vector<double> density(n, 0.0);
  for (std::size_t s = 0; s < n; ++s) {
    double sum = 0;
    std::size_t count = 0;
    for (const std::uint32_t u : reference) {
      if (u == s) continue;
      sum += cosine(vectors[s], vectors[u]);
      ++count;
    }
    density[s] = count ? sum / static_cast<double>(count) : 1.0;  // a pool of one: nothing to be unlike
  }
  return density;
}

std::vector<RankedPlan> rank_by_uncertainty(const crf::Model& model, const crf::Dataset& pool,
                                            std::span<const std::uint32_t> candidates, UncertaintyMeasure measure,
                                            std::span<const double> density, double beta, unsigned threads) {
  if (!density.empty() && density.size() != pool.sequence_count())
    throw std::invalid_argument("rank_by_uncertainty: one density per pool sequence expected");
  std::vector<RankedPlan> ranked(candidates.size());
  for_each_job(candidates.size(), threads, [&](std::size_t k) {
    RankedPlan& r = ranked[k];
    r.sequence = candidates[k];
    r.uncertainty = sequence_uncertainty(model, model.encode(pool, r.sequence), measure);
    r.density = density.empty() ? 1.0 : density[r.sequence];
    r.score = beta == 0 ? r.uncertainty : r.uncertainty * std::pow(r.density, beta);
  });
  std::stable_sort(ranked.begin(), ranked.end(), [](const RankedPlan& a, const RankedPlan& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.sequence < b.sequence;
  });
  return ranked;
}

}  // namespace explica::stages
