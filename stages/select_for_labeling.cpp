// The select_for_labeling stage (select_for_labeling.hpp): a simulated labeling study, rounds of
// train -> choose plans -> reveal their labels, per strategy and repetition.
#include "stages/select_for_labeling.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "formats/memory_stream.hpp"
#include "formats/record_registry.hpp"
#include "stages/featurize.hpp"
#include "stages/label_panel.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/measures/panel_truth.hpp"
#include "stages/parallel_jobs.hpp"
#include "stages/portable_random.hpp"

namespace explica::stages {
namespace {

using Labels = std::vector<formats::StepLabel>;

std::string shortest(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return error == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

// One plan of an input: its items, and every labeling of it there is.
struct HeldPlan {
  std::string plan_id, group_id;
  std::vector<formats::FeatureItem> items;  // unlabeled
  std::vector<Labels> annotators;           // the panel's sequences (empty without a panel)
  Labels record_labels;                     // the (first) record's own labels
};

// Reads an input, one entry per plan_id (a panel's "each" records of a plan are one plan), and
// featurizes it with the model's templates.
std::vector<HeldPlan> read_plans(formats::RecordSource<formats::LabeledPlan>& source, const LabelBudgetParameters& p,
                                 const std::string& role) {
  std::vector<formats::LabeledPlan> unlabeled;
  std::vector<HeldPlan> held;
  std::set<std::string> seen;
  formats::LabeledPlan plan;
  while (source.next(plan)) {
    if (!seen.insert(plan.plan.plan_id).second) continue;
    if (plan.labels.empty())
      throw std::invalid_argument(role + " plan " + plan.plan.plan_id + " has no labels: the simulation reveals labels that exist");
    HeldPlan h;
    h.plan_id = plan.plan.plan_id;
    h.group_id = plan.plan.problem.group_id.empty() ? plan.plan.problem.problem_id : plan.plan.problem.group_id;
    h.annotators = measures::panel_labels_of(plan.plan.problem);
    h.record_labels = plan.labels;
    for (const auto& labels : h.annotators)
      if (labels.size() != plan.plan.actions.size() + 1)
        throw std::invalid_argument(role + " plan " + h.plan_id + ": a panel sequence has " + std::to_string(labels.size()) +
                                    " labels for " + std::to_string(plan.plan.actions.size() + 1) + " steps");
    held.push_back(std::move(h));
    plan.labels.clear();
    unlabeled.push_back(std::move(plan));
  }
  if (held.empty()) throw std::invalid_argument("the " + role + " input has no plans");
  formats::VectorSource<formats::LabeledPlan> plans(std::move(unlabeled));
  formats::VectorSink<formats::FeatureSequence> sequences;
  featurize(plans, sequences, FeaturizeParameters{p.templates, p.scheme, p.threads});
  for (std::size_t k = 0; k < held.size(); ++k) held[k].items = std::move(sequences.records[k].items);
  return held;
}

// The labels repetition r reveals for plan `h` of the pool.
const Labels& pool_labels(const HeldPlan& h, const LabelBudgetParameters& p, std::uint32_t r) {
  if (!p.labels_from_annotator || h.annotators.empty()) return h.record_labels;
  std::mt19937_64 rng(derived_seed(derived_seed(p.seed, r), identity_hash(h.plan_id)));
  return h.annotators[static_cast<std::size_t>(uniform_below(rng, h.annotators.size()))];
}

crf::Dataset make_dataset(const std::vector<HeldPlan>& plans, LabelScheme scheme,
                          const std::function<const Labels&(std::size_t)>& labels_of) {
  crf::DatasetBuilder builder;
  std::vector<crf::NamedAttribute> attributes;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const HeldPlan& h = plans[k];
    const Labels& labels = labels_of(k);
    if (labels.size() != h.items.size())
      throw std::invalid_argument("plan " + h.plan_id + " has " + std::to_string(labels.size()) + " labels for " +
                                  std::to_string(h.items.size()) + " steps");
    for (std::size_t t = 0; t < h.items.size(); ++t) {
      attributes.clear();
      for (const auto& a : h.items[t].attributes) attributes.push_back({a.name, a.value});
      builder.add_item(attributes, encode_step_label(labels[t], scheme));
    }
    builder.end_sequence(h.plan_id, h.group_id);
  }
  return builder.finish();
}

// The test plans as the measurements read them.
struct TestSet {
  crf::Dataset data;                   // gold labels: the panel's majority (else the record's)
  std::vector<double> theta_true, beta_true;
};

TestSet make_test_set(const std::vector<HeldPlan>& plans, const LabelBudgetParameters& p) {
  const auto theta = measures::make_explicability_measure(p.explicability);
  const auto beta = measures::make_predictability_measure(p.predictability);
  std::vector<Labels> gold(plans.size());
  TestSet t;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const HeldPlan& h = plans[k];
    gold[k] = h.annotators.empty() ? h.record_labels : majority_labels(h.annotators);
    t.theta_true.push_back(h.annotators.empty() ? (*theta)(gold[k]) : measures::panel_mean(*theta, h.annotators));
    t.beta_true.push_back(h.annotators.empty() ? (*beta)(gold[k]) : measures::panel_mean(*beta, h.annotators));
  }
  t.data = make_dataset(plans, p.scheme, [&](std::size_t k) -> const Labels& { return gold[k]; });
  return t;
}

void measure(const crf::Model& model, const TestSet& test, const LabelBudgetParameters& p, LabelBudgetPoint& point) {
  const auto theta = measures::make_explicability_measure(p.explicability);
  const auto beta = measures::make_predictability_measure(p.predictability);
  const crf::Dataset& data = test.data;
  std::uint64_t items = 0, right = 0, current_right = 0;
  double theta_error = 0, beta_error = 0;
  std::vector<std::uint32_t> predicted;
  Labels guess;
  for (std::size_t s = 0; s < data.sequence_count(); ++s) {
    model.tag(model.encode(data, s), predicted);
    guess.clear();
    for (std::size_t t = 0; t < predicted.size(); ++t) {
      const std::string_view gold = data.labels.name(data.item_labels[data.sequence_begin[s] + t]);
      const std::string_view label = model.label_name(predicted[t]);
      guess.push_back(decode_step_label(label, p.scheme));
      right += gold == label;
      current_right += decode_step_label(gold, p.scheme).current == guess.back().current;
    }
    items += predicted.size();
    theta_error += std::abs((*theta)(guess) - test.theta_true[s]);
    if (p.scheme == LabelScheme::Pair) beta_error += std::abs((*beta)(guess) - test.beta_true[s]);
  }
  const double plans = static_cast<double>(data.sequence_count());
  point.test_plans = data.sequence_count();
  point.theta_error = theta_error / plans;
  point.beta_error = p.scheme == LabelScheme::Pair ? beta_error / plans : formats::kUndefined;
  point.accuracy = static_cast<double>(right) / static_cast<double>(items);
  point.current_accuracy = static_cast<double>(current_right) / static_cast<double>(items);
}

// What one repetition shares between its jobs.
struct Repetition {
  crf::Dataset data;                    // the pool with this repetition's labels
  std::vector<std::uint32_t> shuffle;   // the seed set first, then random's order
};

Repetition make_repetition(const std::vector<HeldPlan>& pool, const LabelBudgetParameters& p, std::uint32_t r) {
  Repetition rep;
  rep.data = make_dataset(pool, p.scheme, [&](std::size_t k) -> const Labels& { return pool_labels(pool[k], p, r); });
  rep.shuffle.resize(pool.size());
  std::iota(rep.shuffle.begin(), rep.shuffle.end(), 0u);
  std::mt19937_64 rng(derived_seed(p.seed ^ 0x5eed5e75ULL, r));
  portable_shuffle(rep.shuffle, rng);
  return rep;
}

struct Job {
  std::uint32_t repetition = 0;
  std::string strategy;  // "all", "uncertainty", "random"
};

class Simulation {
 public:
  Simulation(std::vector<HeldPlan> pool, TestSet test, const LabelBudgetParameters& p)
      : pool_(std::move(pool)), test_(std::move(test)), p_(p) {
    for (const auto& h : pool_) pool_actions_ += h.items.size();
    options_ = p.trainer;
    options_.threads = 1;
    options_.on_iteration = nullptr;
  }

  // The density of each pool plan (the attributes are the same in every repetition).
  void compute_density(const crf::Dataset& any_repetition) {
    if (p_.density_beta != 0) density_ = pool_density(any_repetition, p_.density_reference, p_.seed);
  }

  std::vector<LabelBudgetPoint> run(const Job& job) const {
    const Repetition rep = make_repetition(pool_, p_, job.repetition);
    if (job.strategy == "all") {
      LabelBudgetPoint point = base_point(job);
      const crf::Model model = crf::train(rep.data, crf::all_sequences(rep.data), options_);
      point.labeled_plans = pool_.size();
      point.labeled_actions = pool_actions_;
      measure(model, test_, p_, point);
      return {point};
    }
    std::vector<LabelBudgetPoint> points;
    std::vector<char> labeled(pool_.size(), 0);
    std::vector<std::uint32_t> labeled_list;
    std::uint64_t actions = 0;
    std::size_t next_random = 0;
    std::vector<formats::KeyValue> chosen;
    auto add = [&](std::uint32_t s) {
      labeled[s] = 1;
      labeled_list.push_back(s);
      actions += pool_[s].items.size();
    };
    for (; next_random < std::min<std::size_t>(p_.seed_plans, pool_.size()); ++next_random) add(rep.shuffle[next_random]);
    crf::Model model;
    bool have_model = false;
    for (std::uint32_t round = 0;; ++round) {
      std::vector<std::uint32_t> subset = labeled_list;
      std::sort(subset.begin(), subset.end());
      model = crf::train(rep.data, subset, options_, have_model ? &model : nullptr);
      have_model = true;
      LabelBudgetPoint point = base_point(job);
      point.round = round;
      point.labeled_plans = labeled_list.size();
      point.labeled_actions = actions;
      point.chosen = std::move(chosen);
      chosen.clear();
      measure(model, test_, p_, point);
      points.push_back(std::move(point));
      if (labeled_list.size() == pool_.size() || (p_.max_rounds && round + 1 >= p_.max_rounds)) break;
      if (job.strategy == "random") {
        for (std::uint32_t k = 0; k < p_.batch && next_random < pool_.size(); ++k, ++next_random) {
          const std::uint32_t s = rep.shuffle[next_random];
          chosen.push_back({pool_[s].plan_id, "position=" + std::to_string(next_random)});
          add(s);
        }
      } else {
        std::vector<std::uint32_t> candidates;
        for (std::uint32_t s = 0; s < pool_.size(); ++s)
          if (!labeled[s]) candidates.push_back(s);
        const auto ranked = rank_by_uncertainty(model, rep.data, candidates, p_.measure, density_, p_.density_beta, 1);
        for (std::size_t k = 0; k < std::min<std::size_t>(p_.batch, ranked.size()); ++k) {
          const RankedPlan& r = ranked[k];
          chosen.push_back({pool_[r.sequence].plan_id, "score=" + shortest(r.score) + " uncertainty=" +
                                                           shortest(r.uncertainty) + " density=" + shortest(r.density)});
          add(r.sequence);
        }
      }
    }
    return points;
  }

  const std::vector<HeldPlan>& pool() const { return pool_; }

 private:
  LabelBudgetPoint base_point(const Job& job) const {
    LabelBudgetPoint point;
    point.strategy = job.strategy;
    if (job.strategy == "uncertainty") {
      point.measure = uncertainty_measure_name(p_.measure);
      point.density_beta = p_.density_beta;
    }
    point.repetition = job.repetition;
    point.pool_plans = pool_.size();
    point.pool_actions = pool_actions_;
    point.templates = p_.templates.spec();
    point.labels_from = p_.labels_from_annotator ? "annotator" : "record";
    return point;
  }

  std::vector<HeldPlan> pool_;
  TestSet test_;
  const LabelBudgetParameters& p_;
  crf::TrainerOptions options_;
  std::uint64_t pool_actions_ = 0;
  std::vector<double> density_;
};

void check_parameters(const LabelBudgetParameters& p) {
  if (p.strategies.empty()) throw std::invalid_argument("no strategies to compare (uncertainty, random)");
  std::set<std::string> seen;
  for (const auto& s : p.strategies) {
    if (s != "uncertainty" && s != "random")
      throw std::invalid_argument("strategy '" + s + "': uncertainty or random");
    if (!seen.insert(s).second) throw std::invalid_argument("strategy '" + s + "' is listed twice");
  }
  if (p.seed_plans == 0) throw std::invalid_argument("seed_plans must be at least 1 (a model needs labels to start)");
  if (p.batch == 0) throw std::invalid_argument("batch must be at least 1");
  if (p.repetitions == 0 || p.repetitions > kMaxLabelBudgetRepetitions)
    throw std::invalid_argument("repetitions must be in [1, " + std::to_string(kMaxLabelBudgetRepetitions) + "]");
  if (!std::isfinite(p.density_beta) || p.density_beta < 0)
    throw std::invalid_argument("density (the exponent β) must be finite and >= 0");
  crf::validate_trainer_options(p.trainer);
}

}  // namespace

std::vector<LabelBudgetPoint> simulate_label_budget(formats::RecordSource<formats::LabeledPlan>& pool_source,
                                                    formats::RecordSource<formats::LabeledPlan>& test_source,
                                                    const LabelBudgetParameters& p) {
  check_parameters(p);
  std::vector<HeldPlan> pool = read_plans(pool_source, p, "pool");
  if (pool.size() <= p.seed_plans)
    throw std::invalid_argument("the pool has " + std::to_string(pool.size()) + " plans, not more than seed_plans = " +
                                std::to_string(p.seed_plans) + ": nothing left to choose");
  TestSet test = make_test_set(read_plans(test_source, p, "test"), p);
  Simulation simulation(std::move(pool), std::move(test), p);
  simulation.compute_density(make_repetition(simulation.pool(), p, 0).data);

  std::vector<Job> jobs;
  for (std::uint32_t r = 0; r < p.repetitions; ++r) {
    jobs.push_back({r, "all"});
    for (const auto& s : p.strategies) jobs.push_back({r, s});
  }
  std::vector<std::vector<LabelBudgetPoint>> results(jobs.size());
  for_each_job(jobs.size(), p.threads, [&](std::size_t k) { results[k] = simulation.run(jobs[k]); });
  std::vector<LabelBudgetPoint> out;
  for (auto& r : results) out.insert(out.end(), std::make_move_iterator(r.begin()), std::make_move_iterator(r.end()));
  return out;
}

}  // namespace explica::stages
