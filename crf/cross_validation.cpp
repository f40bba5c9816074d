#include "crf/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "formats/content_hash.hpp"

namespace explica::crf {

MeanSd mean_sd(const std::vector<double>& values) {
  MeanSd r;
  if (values.empty()) return r;
  for (const double v : values) r.mean += v;
  r.mean /= double(values.size());
  if (values.size() > 1) {
    double ss = 0;
    for (const double v : values) ss += (v - r.mean) * (v - r.mean);
    r.sd = std::sqrt(ss / double(values.size() - 1));
  }
  return r;
}

std::vector<std::uint32_t> assign_group_folds(const Dataset& data, std::size_t folds, std::uint64_t seed) {
  if (folds < 2) throw std::invalid_argument("cross-validation needs at least 2 folds");
  struct Group {
    std::string id;
    std::uint64_t order = 0;
    std::uint64_t items = 0;
    std::vector<std::uint32_t> sequences;
  };
  std::vector<Group> groups;
  std::unordered_map<std::string, std::size_t> index_of;
  for (std::uint32_t s = 0; s < data.sequence_count(); ++s) {
    const std::string& g = s < data.group_ids.size() ? data.group_ids[s] : data.sequence_ids[s];
    auto [it, added] = index_of.emplace(g, groups.size());
    if (added) groups.push_back(Group{g, formats::hash64(std::to_string(seed) + '\0' + g), 0, {}});
    groups[it->second].items += data.sequence_length(s);
    groups[it->second].sequences.push_back(s);
  }
  if (groups.size() < folds)
    throw std::invalid_argument("cross-validation: " + std::to_string(groups.size()) + " groups cannot fill " +
                                std::to_string(folds) + " folds");
  std::sort(groups.begin(), groups.end(),
            [](const Group& a, const Group& b) { return a.order != b.order ? a.order < b.order : a.id < b.id; });
  std::vector<std::uint64_t> load(folds, 0);
  std::vector<std::uint32_t> fold_of(data.sequence_count(), 0);
  for (const auto& g : groups) {
    const auto f = static_cast<std::uint32_t>(std::min_element(load.begin(), load.end()) - load.begin());
    load[f] += g.items;
    for (const auto s : g.sequences) fold_of[s] = f;
  }
  return fold_of;
}

CrossValidationResult cross_validate(const Dataset& data, const CrossValidationOptions& options) {
  const auto fold_of = assign_group_folds(data, options.folds, options.seed);
  CrossValidationResult result;
  for (std::uint32_t fold = 0; fold < options.folds; ++fold) {
    std::vector<std::uint32_t> train_set, test_set;
    for (std::uint32_t s = 0; s < data.sequence_count(); ++s) (fold_of[s] == fold ? test_set : train_set).push_back(s);
    FoldResult r;
    r.train_sequences = train_set.size();
    r.test_sequences = test_set.size();
    const Model model = train(data, train_set, options.trainer, nullptr, &r.training);
    TaggingEvaluator evaluator;
    std::vector<std::string> gold, guess;
    std::vector<std::string> groups;
    for (const auto s : test_set) {
      const auto predicted = model.tag(model.encode(data, s));
      gold.clear();
      guess.clear();
      for (std::size_t t = 0; t < predicted.size(); ++t) {
        gold.emplace_back(data.labels.name(data.item_labels[data.sequence_begin[s] + t]));
        guess.emplace_back(model.label_name(predicted[t]));
      }
      evaluator.add(gold, guess);
      groups.push_back(data.group_ids[s]);
    }
    std::sort(groups.begin(), groups.end());
    r.test_groups = static_cast<std::size_t>(std::unique(groups.begin(), groups.end()) - groups.begin());
    r.test_items = evaluator.items();
    r.accuracy = evaluator.accuracy();
    r.labels = evaluator.labels();
    r.chunks = evaluator.chunks();
    if (options.on_fold) options.on_fold(fold, r.training);
    result.folds.push_back(std::move(r));
  }
  std::vector<double> accuracy, chunk_f1;
  std::map<std::string, std::vector<double>> p, rc, f1;
  for (const auto& f : result.folds) {
    accuracy.push_back(f.accuracy);
    chunk_f1.push_back(f.chunks.f1());
    for (const auto& [label, s] : f.labels) {
      p[label].push_back(s.precision());
      rc[label].push_back(s.recall());
      f1[label].push_back(s.f1());
    }
  }
  result.accuracy = mean_sd(accuracy);
  result.chunk_f1 = mean_sd(chunk_f1);
  for (const auto& [label, values] : f1) result.labels[label] = {mean_sd(p[label]), mean_sd(rc[label]), mean_sd(values)};
  return result;
}

}  // namespace explica::crf
