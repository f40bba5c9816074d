#include "crf/holdout_evaluation.hpp"

#include <vector>

#include "crf/chain_inference.hpp"

namespace explica::crf {

HoldoutScores evaluate_holdout(const Dataset& data, std::span<const std::uint32_t> sequences, const FeatureIndex& index,
                               std::span<const double> weights) {
  HoldoutScores out;
  const std::uint32_t L = index.label_count;
  out.labels.resize(L);
  for (std::uint32_t y = 0; y < L; ++y) out.labels[y].name = std::string(data.labels.name(y));
  const TransitionTables tables = make_transition_tables(index, weights);
  Workspace ws;
  std::vector<std::uint32_t> path;
  for (const auto s : sequences) {
    const std::size_t T = data.sequence_length(s);
    if (T == 0) continue;
    ws.reserve(T, L);
    const SequenceView view = sequence_view(data, s, ws.attribute_ids);
    compute_state_scores(index, weights, view, ws.scores);
    path.resize(T);
    viterbi(tables, T, ws, path);
    std::size_t correct = 0;
    for (std::size_t t = 0; t < T; ++t) {
      const std::uint32_t reference = data.item_labels[data.sequence_begin[s] + t];
      ++out.labels[reference].reference;
      ++out.labels[path[t]].model;
      if (path[t] == reference) {
        ++out.labels[reference].match;
        ++correct;
      }
    }
    out.items += T;
    out.items_correct += correct;
    ++out.sequences;
    out.sequences_correct += correct == T;
  }
  return out;
}

}  // namespace explica::crf
