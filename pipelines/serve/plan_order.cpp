// The order `explica serve` offers plans in, and its background retraining (plan_order.hpp).
#include "pipelines/serve/plan_order.hpp"

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "formats/memory_stream.hpp"
#include "stages/featurize.hpp"
#include "stages/portable_random.hpp"

namespace explica::pipelines::serve {

OrderKind parse_order_kind(const std::string& name) {
  if (name == "file") return OrderKind::file;
  if (name == "uncertainty") return OrderKind::uncertainty;
  if (name == "random") return OrderKind::random;
  throw std::invalid_argument("order '" + name + "': file, uncertainty or random");
}

std::string order_kind_name(OrderKind kind) {
  switch (kind) {
    case OrderKind::file: return "file";
    case OrderKind::uncertainty: return "uncertainty";
    case OrderKind::random: return "random";
  }
  return "file";
}

PlanOrder::PlanOrder(const std::vector<formats::Plan>& plans, OrderOptions options,
                     std::shared_ptr<const crf::Model> model, stages::FeatureTemplates templates,
                     stages::LabelScheme scheme, std::function<void(const ModelVersion&)> on_model)
    : options_(std::move(options)), scheme_(scheme), on_model_(std::move(on_model)), model_(std::move(model)) {
  if (options_.kind == OrderKind::file) throw std::invalid_argument("PlanOrder: the file order is the service's own");
  if (options_.overlap == 0) throw std::invalid_argument("--overlap must be at least 1");
  options_.trainer.threads = 1;  // a background thread, not the machine
  options_.trainer.on_iteration = nullptr;
  // The random order: one seeded permutation of the plans.
  std::vector<std::size_t> permutation(plans.size());
  std::iota(permutation.begin(), permutation.end(), std::size_t{0});
  std::mt19937_64 rng(options_.seed);
  stages::portable_shuffle(permutation, rng);
  random_position_.resize(plans.size());
  for (std::size_t k = 0; k < permutation.size(); ++k) random_position_[permutation[k]] = k;
  if (options_.kind == OrderKind::random) return;

  if (!model_) throw std::invalid_argument("--order uncertainty needs a model (--model)");
  std::vector<formats::LabeledPlan> unlabeled;
  for (const auto& p : plans) unlabeled.push_back({p, {}, ""});
  formats::VectorSource<formats::LabeledPlan> source(std::move(unlabeled));
  formats::VectorSink<formats::FeatureSequence> sequences;
  stages::featurize(source, sequences, stages::FeaturizeParameters{templates, scheme, 0});
  crf::DatasetBuilder builder;
  std::vector<crf::NamedAttribute> attributes;
  for (auto& s : sequences.records) {
    for (const auto& item : s.items) {
      attributes.clear();
      for (const auto& a : item.attributes) attributes.push_back({a.name, a.value});
      builder.add_item(attributes, "");
    }
    builder.end_sequence(s.sequence_id, s.group_id);
    for (auto& item : s.items) item.label.clear();
    items_.push_back(std::move(s.items));
  }
  pool_ = builder.finish();
  if (options_.density_beta != 0) density_ = stages::pool_density(pool_, stages::kDefaultDensityReference, options_.seed);
  ranking_ = rank(*model_, 0);
}

PlanOrder::~PlanOrder() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

PlanOrder::Ranking PlanOrder::rank(const crf::Model& model, std::uint64_t version) const {
  std::vector<std::uint32_t> all(pool_.sequence_count());
  std::iota(all.begin(), all.end(), 0u);
  Ranking r;
  r.version = version;
  r.by_plan.resize(all.size());
  for (const auto& ranked : stages::rank_by_uncertainty(model, pool_, all, options_.measure, density_,
                                                        options_.density_beta, 1))
    r.by_plan[ranked.sequence] = ranked;
  return r;
}

std::optional<PlanChoice> PlanOrder::choose(const std::vector<char>& eligible) const {
  std::optional<PlanChoice> best;
  if (options_.kind == OrderKind::random) {
    for (std::size_t k = 0; k < eligible.size(); ++k)
      if (eligible[k] && (!best || random_position_[k] < best->score)) {
        best = PlanChoice{k, "random", static_cast<double>(random_position_[k]), 0, 1, 0};
      }
    return best;
  }
  std::lock_guard lock(mutex_);
  for (std::size_t k = 0; k < eligible.size() && k < ranking_.by_plan.size(); ++k) {
    if (!eligible[k]) continue;
    const stages::RankedPlan& r = ranking_.by_plan[k];
    if (best && !(r.score > best->score)) continue;  // ties: the earlier plan
    best = PlanChoice{k, stages::uncertainty_measure_name(options_.measure), r.score, r.uncertainty, r.density,
                      ranking_.version};
  }
  return best;
}

void PlanOrder::add_labels(std::size_t plan, std::vector<formats::StepLabel> labels) {
  if (options_.kind != OrderKind::uncertainty) return;
  {
    std::lock_guard lock(mutex_);
    labeled_.emplace_back(plan, std::move(labels));
    ++pending_;
  }
  changed_.notify_all();
}

std::uint64_t PlanOrder::model_version() const {
  std::lock_guard lock(mutex_);
  return ranking_.version;
}

void PlanOrder::start(std::uint64_t last_version) {
  if (options_.kind != OrderKind::uncertainty) return;
  std::lock_guard lock(mutex_);
  if (started_) return;
  started_ = true;
  next_version_ = last_version + 1;
  // Labels replayed from the journal: due now (the retrain_seconds clock starts long ago).
  last_training_ = std::chrono::steady_clock::now() - std::chrono::hours(24 * 365);
  if (!pending_ || (!options_.retrain_every && options_.retrain_seconds <= 0)) last_training_ = std::chrono::steady_clock::now();
  else if (options_.retrain_every) pending_ = std::max<std::size_t>(pending_, options_.retrain_every);
  if (options_.retrain_every || options_.retrain_seconds > 0) thread_ = std::thread([this] { retrain_loop(); });
}

bool PlanOrder::triggered() const {
  if (stop_ || !pending_) return false;
  if (options_.retrain_every && pending_ >= options_.retrain_every) return true;
  return options_.retrain_seconds > 0 &&
         std::chrono::steady_clock::now() >= last_training_ + std::chrono::duration<double>(options_.retrain_seconds);
}

void PlanOrder::wait_until_idle() const {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return stop_ || (!training_ && !triggered()); });
}

void PlanOrder::retrain_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (options_.retrain_seconds > 0 && pending_) {
      const auto due = last_training_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                            std::chrono::duration<double>(options_.retrain_seconds));
      changed_.wait_until(lock, due, [this] { return stop_ || triggered(); });
    } else {
      changed_.wait(lock, [this] { return stop_ || triggered() || (options_.retrain_seconds > 0 && pending_); });
    }
    if (stop_) return;
    if (!triggered()) continue;
    const auto labeled = labeled_;
    const std::shared_ptr<const crf::Model> initial = model_;
    pending_ = 0;
    training_ = true;
    last_training_ = std::chrono::steady_clock::now();
    lock.unlock();

    ModelVersion outcome;
    std::shared_ptr<const crf::Model> trained;
    Ranking ranking;
    try {
      crf::DatasetBuilder builder;
      std::vector<crf::NamedAttribute> attributes;
      std::set<std::size_t> plans;
      for (const auto& [plan, labels] : labeled) {
        const auto& items = items_.at(plan);
        if (labels.size() != items.size()) throw std::invalid_argument("labels do not match the plan's steps");
        for (std::size_t t = 0; t < items.size(); ++t) {
          attributes.clear();
          for (const auto& a : items[t].attributes) attributes.push_back({a.name, a.value});
          builder.add_item(attributes, stages::encode_step_label(labels[t], scheme_));
        }
        builder.end_sequence();
        plans.insert(plan);
      }
      const crf::Dataset data = builder.finish();
      trained = std::make_shared<const crf::Model>(
          crf::train(data, crf::all_sequences(data), options_.trainer, initial.get()));
      outcome.sequences = labeled.size();
      outcome.plans = plans.size();
    } catch (const std::exception& e) {
      outcome.error = e.what();
    }
    lock.lock();
    if (stop_) return;
    if (trained) {
      outcome.version = next_version_++;
      lock.unlock();
      ranking = rank(*trained, outcome.version);  // outside the lock: choose() keeps answering
      lock.lock();
      if (stop_) return;
      model_ = trained;
      ranking_ = std::move(ranking);
    }
    lock.unlock();
    if (on_model_) on_model_(outcome);  // journaled before wait_until_idle() returns
    lock.lock();
    training_ = false;
    changed_.notify_all();
  }
}

}  // namespace explica::pipelines::serve
