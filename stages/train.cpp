#include "stages/train.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>

#include "crf/feature_sequence_data.hpp"
#include "stages/domain_identity.hpp"

namespace explica::stages {
namespace {

// Remembers the templates of the sequences passing through, and refuses a mixture.
class TemplateWatcher final : public formats::RecordSource<formats::FeatureSequence> {
 public:
  TemplateWatcher(formats::RecordSource<formats::FeatureSequence>& inner, const std::string* required)
      : inner_(inner), required_(required) {}
  bool next(formats::FeatureSequence& s) override {
    if (!inner_.next(s)) return false;
    if (required_ && s.templates != *required_)
      throw std::invalid_argument("sequence " + s.sequence_id + " was made with templates '" + s.templates +
                                  "', but the selection chose '" + *required_ + "'");
    if (templates_.empty()) templates_ = s.templates;
    else if (s.templates != templates_)
      throw std::runtime_error("sequence " + s.sequence_id + " was made with templates '" + s.templates +
                               "', earlier ones with '" + templates_ + "'");
    for (const auto& item : s.items) {
      pair_labels_ = pair_labels_ || item.label.find('>') != std::string::npos;
      // The tasks the labels name ("A>B", "A+B>-"; "-" is ∅, START the plan's start).
      std::size_t start = 0;
      for (std::size_t i = 0; i <= item.label.size(); ++i)
        if (i == item.label.size() || item.label[i] == '>' || item.label[i] == '+') {
          const std::string task = item.label.substr(start, i - start);
          if (!task.empty() && task != "-" && task != "START") tasks_.insert(task);
          start = i + 1;
        }
    }
    // The domains of the corpus (stages/domain_identity.hpp), each recorded once, in order of
    // first appearance (a sequence that records none, e.g. from CoNLL text, adds nothing).
    if (!s.attributes.empty())
      if (const auto domain = model_domain(s.attributes)) {
        const bool known = std::any_of(domains_.begin(), domains_.end(),
                                       [&](const DomainIdentity& d) { return !domain_mismatch(d, *domain); });
        if (!known) {
          domains_.push_back(*domain);
          domain_keys_.insert(domain_keys_.end(), s.attributes.begin(), s.attributes.end());
        }
      }
    return true;
  }
  std::string templates_;
  bool pair_labels_ = false;
  std::vector<DomainIdentity> domains_;
  std::set<std::string> tasks_;
  std::vector<formats::KeyValue> domain_keys_;

 private:
  formats::RecordSource<formats::FeatureSequence>& inner_;
  const std::string* required_;
};

}  // namespace

TrainingCost estimate_training(const crf::Dataset& data, const crf::TrainerOptions& options) {
  TrainingCost c;
  c.sequences = data.sequence_count();
  c.items = data.item_count();
  c.labels = data.labels.size();
  c.attributes = data.attributes.size();
  c.occurrences = data.attribute_occurrences();
  std::set<std::string_view> current;
  for (std::uint32_t j = 0; j < data.labels.size(); ++j) {
    const std::string_view name = data.labels.name(j);
    current.insert(name.substr(0, name.find('>')));
  }
  c.current_labels = current.size();
  const double L = static_cast<double>(c.labels), A = static_cast<double>(c.attributes);
  const double state = std::min(A * L, static_cast<double>(c.occurrences));
  c.features = state + L * L + 2 * L;
  std::uint32_t longest = 0;
  for (std::size_t s = 0; s < c.sequences; ++s) longest = std::max(longest, data.sequence_length(s));
  const double threads = std::max(1u, options.threads);
  c.memory_mb = (c.features * (2.0 * options.memory + 4) + threads * (4.0 * longest * L + L * L)) * 8 / (1024 * 1024);
  c.iterations = options.max_iterations.value_or(0) > 0 ? *options.max_iterations : 100;
  const double per_attribute = A > 0 ? std::min(L, state / A) : 0;
  const double work = 3.0 * static_cast<double>(c.items) * L * L + static_cast<double>(c.occurrences) * per_attribute;
  c.minutes = work * c.iterations / (5e8 * threads) / 60;
  return c;
}

std::string TrainingCost::describe() const {
  std::string labels_text = std::to_string(labels) + " labels";
  if (current_labels != labels) labels_text += " (current>next pairs of " + std::to_string(current_labels) + " current labels)";
  return fmt::format("{} sequences, {} items, {}, {} attributes: about {:.0f} features, {:.0f} MB, {:.1f} min for {} "
                     "iterations (estimated from these counts)",
                     sequences, items, labels_text, attributes, features, memory_mb, minutes, iterations);
}

TrainResult train(formats::RecordSource<formats::FeatureSequence>& sequences, const crf::TrainerOptions& options,
                  const std::string* required_templates, const TrainBounds& bounds,
                  const std::function<void(const TrainingCost&)>& on_estimate) {
  TemplateWatcher watched(sequences, required_templates);
  const crf::Dataset data = crf::read_feature_sequences(watched);
  if (data.sequence_count() == 0) throw std::runtime_error("no training sequences");
  const TrainingCost cost = estimate_training(data, options);
  if (on_estimate) on_estimate(cost);
  const bool slow = bounds.max_minutes > 0 && cost.minutes > bounds.max_minutes;
  const bool big = bounds.max_memory_mb > 0 && cost.memory_mb > bounds.max_memory_mb;
  if (slow || big)
    throw TrainingTooLarge(fmt::format(
        "the model would not fit the bound: {}; over {}. Fewer labels: with an untyped domain keep permute's "
        "roles = auto (renaming within inferred roles), lower permute's per_plan, set featurize's label_scheme = current "
        "(labels instead of label pairs), or declare fewer tasks in the tasks file; or raise train's {}",
        cost.describe(),
        slow ? fmt::format("max_minutes = {:g}", bounds.max_minutes) : fmt::format("max_memory_mb = {:g}", bounds.max_memory_mb),
        slow ? "max_minutes" : "max_memory_mb"));
  TrainResult result;
  result.model = crf::train(data, crf::all_sequences(data), options, nullptr, &result.report);
  result.provenance = {{"templates", watched.templates_}, {"label_scheme", watched.pair_labels_ ? "pair" : "current"}};
  result.provenance.insert(result.provenance.end(), watched.domain_keys_.begin(), watched.domain_keys_.end());
  if (!watched.domain_keys_.empty()) {
    std::string tasks;
    for (const auto& t : watched.tasks_) tasks += (tasks.empty() ? "" : ",") + t;
    result.provenance.push_back({"tasks", tasks});
  }
  return result;
}

}  // namespace explica::stages
