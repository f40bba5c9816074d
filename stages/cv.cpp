// The cv stage (stages/cv.hpp): grouped k-fold cross-validation over a grid of candidate models,
// and the choice of one.  The fold assignment is crf::assign_group_folds'; this file adds what a
// pipeline needs beyond token accuracy: θ/β errors from decoded labels, a candidate grid, the
// choice, and thread-count-independent parallel trainings.
#include "stages/cv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "crf/cross_validation.hpp"
#include "crf/feature_sequence_data.hpp"
#include "stages/featurize.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/parallel_jobs.hpp"

namespace explica::stages {
namespace {

std::string shortest(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return error == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

// One corpus of the grid: the sequences of one template set.
struct Corpus {
  std::string templates;  // canonical spec
  LabelScheme scheme = LabelScheme::Pair;
  crf::Dataset data;
};

// Adds FeatureSequence records to a data set as they arrive, checking what cross-validation
// needs of them: labeled items, one template set, one label scheme.
class CorpusSink final : public formats::RecordSink<formats::FeatureSequence> {
 public:
  explicit CorpusSink(Corpus& corpus) : corpus_(corpus) {}
  void put(const formats::FeatureSequence& s) override {
    if (!seen_) corpus_.templates = s.templates;
    else if (s.templates != corpus_.templates)
      throw std::invalid_argument("sequence " + s.sequence_id + " was made with templates '" + s.templates +
                                  "', earlier ones with '" + corpus_.templates + "'");
    for (std::size_t i = 0; i < s.items.size(); ++i) {
      const std::string& label = s.items[i].label;
      if (label.empty())
        throw std::invalid_argument("sequence " + s.sequence_id + ", item " + std::to_string(i) +
                                    " has no label: cross-validation needs labeled plans");
      const bool pair = label.find('>') != std::string::npos;
      if (!seen_) corpus_.scheme = pair ? LabelScheme::Pair : LabelScheme::Current;
      else if (pair != (corpus_.scheme == LabelScheme::Pair))
        throw std::invalid_argument("sequence " + s.sequence_id + " mixes pair labels (current>next) with current-only ones");
      seen_ = true;
    }
    crf::add_feature_sequence(builder_, s);
  }
  void close() override { corpus_.data = builder_.finish(); }

 private:
  Corpus& corpus_;
  crf::DatasetBuilder builder_;
  bool seen_ = false;
};

// The held plans again, without copying them all.
class HeldPlans final : public formats::RecordSource<formats::LabeledPlan> {
 public:
  explicit HeldPlans(const std::vector<formats::LabeledPlan>& plans) : plans_(plans) {}
  bool next(formats::LabeledPlan& plan) override {
    if (next_ == plans_.size()) return false;
    plan = plans_[next_++];
    return true;
  }

 private:
  const std::vector<formats::LabeledPlan>& plans_;
  std::size_t next_ = 0;
};

// Figures of one (candidate, fold) training.
formats::CvFold run_fold(const Corpus& corpus, const std::vector<std::uint32_t>& fold_of, std::uint32_t fold,
                         const crf::TrainerOptions& options, const measures::ExplicabilityMeasure& theta,
                         const measures::PredictabilityMeasure& beta) {
  const crf::Dataset& data = corpus.data;
  std::vector<std::uint32_t> train_set, test_set;
  for (std::uint32_t s = 0; s < data.sequence_count(); ++s) (fold_of[s] == fold ? test_set : train_set).push_back(s);
  formats::CvFold r;
  r.fold = fold;
  r.train_sequences = train_set.size();
  r.test_sequences = test_set.size();
  crf::TrainingReport report;
  const crf::Model model = crf::train(data, train_set, options, nullptr, &report);
  r.iterations = static_cast<std::uint64_t>(report.iterations);
  std::set<std::string> groups;
  std::uint64_t right = 0, current_right = 0;
  double theta_error = 0, beta_error = 0;
  std::vector<std::uint32_t> predicted;
  std::vector<formats::StepLabel> gold_labels, guess_labels;
  for (const auto s : test_set) {
    groups.insert(data.group_ids[s]);
    model.tag(model.encode(data, s), predicted);
    gold_labels.clear();
    guess_labels.clear();
    for (std::size_t t = 0; t < predicted.size(); ++t) {
      const std::string_view gold = data.labels.name(data.item_labels[data.sequence_begin[s] + t]);
      const std::string_view guess = model.label_name(predicted[t]);
      gold_labels.push_back(decode_step_label(gold, corpus.scheme));
      guess_labels.push_back(decode_step_label(guess, corpus.scheme));
      right += gold == guess;
      current_right += gold_labels.back().current == guess_labels.back().current;
    }
    r.test_items += predicted.size();
    theta_error += std::abs(theta(guess_labels) - theta(gold_labels));
    if (corpus.scheme == LabelScheme::Pair) beta_error += std::abs(beta(guess_labels) - beta(gold_labels));
  }
  r.test_groups.assign(groups.begin(), groups.end());
  const double items = static_cast<double>(r.test_items), plans = static_cast<double>(test_set.size());
  r.accuracy = static_cast<double>(right) / items;
  r.current_accuracy = static_cast<double>(current_right) / items;
  r.theta_error = theta_error / plans;
  r.beta_error = corpus.scheme == LabelScheme::Pair ? beta_error / plans : formats::kUndefined;
  return r;
}

formats::MeanSd spread(const std::vector<formats::CvFold>& folds, double formats::CvFold::*field) {
  std::vector<double> values;
  for (const auto& f : folds) values.push_back(f.*field);
  const crf::MeanSd m = crf::mean_sd(values);
  return {m.mean, m.sd};  // NaN in, NaN out: an undefined figure stays undefined
}

bool better(const formats::CvResult& a, const formats::CvResult& b, const std::string& criterion) {
  const double x = criterion == "accuracy" ? a.accuracy.mean
                   : criterion == "theta_error" ? a.theta_error.mean : a.beta_error.mean;
  const double y = criterion == "accuracy" ? b.accuracy.mean
                   : criterion == "theta_error" ? b.theta_error.mean : b.beta_error.mean;
  if (x != y) return criterion == "accuracy" ? x > y : x < y;
  return a.c2 > b.c2;  // equal figures: the more regularized model; earlier template set otherwise
}

std::vector<formats::CvResult> cross_validate_corpora(const std::vector<Corpus>& corpora, const CvParameters& p) {
  if (p.folds < 2 || p.folds > kMaxCvFolds)
    throw std::invalid_argument("folds must be in [2, " + std::to_string(kMaxCvFolds) + "], not " + std::to_string(p.folds));
  if (p.c2_grid.empty()) throw std::invalid_argument("the c2 grid is empty");
  if (corpora.size() * p.c2_grid.size() > kMaxCvGrid)
    throw std::invalid_argument("the grid has " + std::to_string(corpora.size() * p.c2_grid.size()) +
                                " candidates; at most " + std::to_string(kMaxCvGrid));
  check_cv_criterion(p.criterion);
  const auto theta = measures::make_explicability_measure(p.explicability);
  const auto beta = measures::make_predictability_measure(p.predictability);
  for (const auto& corpus : corpora) {
    if (corpus.data.sequence_count() == 0) throw std::invalid_argument("no sequences to cross-validate");
    if (p.criterion == "beta_error" && corpus.scheme != LabelScheme::Pair)
      throw std::invalid_argument("criterion beta_error needs pair labels (current>next); these are current-only");
  }
  // The folds depend on the groups only, which every template set shares: one assignment.
  std::vector<std::vector<std::uint32_t>> fold_of;
  for (const auto& corpus : corpora) fold_of.push_back(crf::assign_group_folds(corpus.data, p.folds, p.seed));

  std::vector<formats::CvResult> results;
  for (const auto& corpus : corpora) {
    std::set<std::string> groups(corpus.data.group_ids.begin(), corpus.data.group_ids.end());
    for (const double c2 : p.c2_grid) {
      formats::CvResult r;
      r.templates = corpus.templates;
      r.c2 = c2;
      r.candidate = "templates=" + templates_name(corpus.templates) + " c2=" + shortest(c2);
      r.label_scheme = corpus.scheme == LabelScheme::Pair ? "pair" : "current";
      r.folds = p.folds;
      r.seed = p.seed;
      r.sequences = corpus.data.sequence_count();
      r.groups = groups.size();
      r.per_fold.resize(p.folds);
      r.criterion = p.criterion;
      results.push_back(std::move(r));
    }
  }
  const std::size_t per_corpus = p.c2_grid.size();
  for_each_job(results.size() * p.folds, p.threads, [&](std::size_t job) {
    const std::size_t candidate = job / p.folds;
    const auto fold = static_cast<std::uint32_t>(job % p.folds);
    const std::size_t c = candidate / per_corpus;
    crf::TrainerOptions options = p.trainer;
    options.c2 = results[candidate].c2;
    options.threads = 1;
    options.on_iteration = nullptr;
    results[candidate].per_fold[fold] = run_fold(corpora[c], fold_of[c], fold, options, *theta, *beta);
  }, p.on_training);
  for (auto& r : results) {
    r.accuracy = spread(r.per_fold, &formats::CvFold::accuracy);
    r.current_accuracy = spread(r.per_fold, &formats::CvFold::current_accuracy);
    r.theta_error = spread(r.per_fold, &formats::CvFold::theta_error);
    r.beta_error = spread(r.per_fold, &formats::CvFold::beta_error);
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < results.size(); ++k)
    if (better(results[k], results[best], p.criterion)) best = k;
  results[best].selected = true;
  return results;
}

}  // namespace

std::vector<double> parse_c2_grid(std::string_view text) {
  std::vector<double> grid;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto comma = text.find(',', start);
    if (comma == std::string_view::npos) comma = text.size();
    std::string_view item = text.substr(start, comma - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double value = 0;
    const auto [end, error] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || error != std::errc() || end != item.data() + item.size() || !std::isfinite(value) || value < 0)
      throw std::invalid_argument("c2 grid '" + std::string(text) + "': '" + std::string(item) +
                                  "' is not a finite number >= 0 (write e.g. 0.01,0.1,1,10)");
    if (std::find(grid.begin(), grid.end(), value) != grid.end())
      throw std::invalid_argument("c2 grid '" + std::string(text) + "' lists " + std::string(item) + " twice");
    grid.push_back(value);
    if (grid.size() > kMaxCvGrid)
      throw std::invalid_argument("c2 grid '" + std::string(text) + "' has more than " + std::to_string(kMaxCvGrid) + " values");
    start = comma + 1;
  }
  return grid;
}

std::vector<FeatureTemplates> parse_templates_grid(std::string_view text) {
  std::vector<FeatureTemplates> grid;
  std::set<std::string> specs;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto bar = text.find('|', start);
    if (bar == std::string_view::npos) bar = text.size();
    const std::string_view item = text.substr(start, bar - start);
    if (item.empty()) throw std::invalid_argument("templates grid '" + std::string(text) + "' has an empty entry");
    FeatureTemplates t;
    try {
      t = FeatureTemplates::parse(item);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("templates grid '" + std::string(text) + "': " + e.what());
    }
    if (!specs.insert(t.spec()).second)
      throw std::invalid_argument("templates grid '" + std::string(text) + "' lists '" + std::string(item) + "' twice");
    grid.push_back(t);
    if (grid.size() > kMaxCvGrid)
      throw std::invalid_argument("templates grid '" + std::string(text) + "' has more than " +
                                  std::to_string(kMaxCvGrid) + " entries");
    start = bar + 1;
  }
  return grid;
}

void check_cv_criterion(std::string_view criterion) {
  if (criterion != "accuracy" && criterion != "theta_error" && criterion != "beta_error")
    throw std::invalid_argument("criterion must be accuracy, theta_error or beta_error, not '" + std::string(criterion) + "'");
}

std::string templates_name(const std::string& spec) {
  if (spec == FeatureTemplates::parse("paper").spec()) return "paper";
  if (spec == FeatureTemplates::parse("ours").spec()) return "ours";
  return spec;
}

std::vector<formats::CvResult> cross_validate_sequences(formats::RecordSource<formats::FeatureSequence>& sequences,
                                                        const CvParameters& parameters) {
  std::vector<Corpus> corpora(1);
  CorpusSink sink(corpora[0]);
  formats::FeatureSequence s;
  while (sequences.next(s)) sink.put(s);
  sink.close();
  return cross_validate_corpora(corpora, parameters);
}

std::vector<formats::CvResult> cross_validate_plans(formats::RecordSource<formats::LabeledPlan>& plans,
                                                    const CvParameters& parameters) {
  std::vector<formats::LabeledPlan> held;
  formats::LabeledPlan plan;
  while (plans.next(plan)) {
    if (plan.labels.empty()) throw std::invalid_argument("plan " + plan.plan.plan_id + " has no labels: cross-validation needs labeled plans");
    held.push_back(std::move(plan));
  }
  const std::vector<FeatureTemplates> grid =
      parameters.templates_grid.empty() ? std::vector<FeatureTemplates>{FeatureTemplates{}} : parameters.templates_grid;
  std::vector<Corpus> corpora(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) {
    HeldPlans source(held);
    CorpusSink sink(corpora[k]);
    featurize(source, sink, FeaturizeParameters{grid[k], parameters.scheme, parameters.threads});
  }
  return cross_validate_corpora(corpora, parameters);
}

const formats::CvResult& selected_candidate(const std::vector<formats::CvResult>& results, const std::string& source) {
  const formats::CvResult* chosen = nullptr;
  for (const auto& r : results) {
    if (!r.selected) continue;
    if (chosen) throw std::invalid_argument(source + ": more than one CvResult is selected (not one cv step's output)");
    chosen = &r;
  }
  if (!chosen) throw std::invalid_argument(source + ": no CvResult is selected (not one cv step's output)");
  return *chosen;
}

}  // namespace explica::stages
