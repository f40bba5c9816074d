// Incremental decoding (ChainState) must equal from-scratch Viterbi on prefix + suffix.
#include <gtest/gtest.h>

#include <cmath>

#include "crf/chain_state.hpp"
#include "crf_test_support.hpp"

namespace explica::crf {
namespace {

using testing::random_dataset;
using testing::random_model;

std::vector<AttributeValue> item_of(const EncodedSequence& seq, std::size_t t) {
  std::vector<AttributeValue> item;
  for (auto k = seq.item_begin[t]; k < seq.item_begin[t + 1]; ++k) item.push_back({seq.attribute_ids[k], seq.values[k]});
  return item;
}

TEST(ChainState, PrefixPlusSuffixEqualsFromScratchViterbi) {
  const Dataset data = random_dataset(31, 30, 12, 8, 4, true);
  const Model model = random_model(data, 32, 2.0);
  for (std::size_t s = 0; s < data.sequence_count(); ++s) {
    const EncodedSequence seq = model.encode(data, s);
    const auto expected = model.tag(seq);
    for (std::size_t split = 0; split <= seq.length(); ++split) {
      ChainState state = start_chain(model);
      for (std::size_t t = 0; t < split; ++t) state = extend(model, state, item_of(seq, t));
      EXPECT_EQ(state.length(), split);
      const auto decoded = viterbi_from(model, state, seq.slice(split, seq.length() - split));
      ASSERT_EQ(decoded, expected) << "sequence " << s << " split at " << split;
    }
  }
}

TEST(ChainState, SiblingsShareTheirPrefixAndStayIndependent) {
  const Dataset data = random_dataset(33, 3, 8, 6, 3, false);
  const Model model = random_model(data, 34, 1.5);
  const EncodedSequence a = model.encode(data, 0), b = model.encode(data, 1);
  const ChainState parent = extend(model, start_chain(model), a.slice(0, 1));
  const ChainState left = extend(model, parent, b);
  const ChainState right = extend(model, parent, a.slice(1, a.length() - 1));
  EXPECT_EQ(left.last()->previous.get() == nullptr, false);
  // right is a's full sequence: its decoding with an empty suffix is a's Viterbi path.
  EXPECT_EQ(viterbi_from(model, right, EncodedSequence{}), model.tag(a));
  // Extending `left` did not disturb `parent`.
  EXPECT_EQ(parent.length(), 1u);
  EXPECT_EQ(viterbi_from(model, parent, a.slice(1, a.length() - 1)), model.tag(a));
}

TEST(ChainState, PrefixPartitionMatchesWholeSequence) {
  const Dataset data = random_dataset(35, 5, 9, 6, 3, true);
  const Model model = random_model(data, 36, 1.0);
  for (std::size_t s = 0; s < data.sequence_count(); ++s) {
    const EncodedSequence seq = model.encode(data, s);
    const ChainState state = extend(model, start_chain(model), seq);
    EXPECT_NEAR(state.prefix_log_partition(model), model.log_partition(seq), 1e-9);
  }
}

// FF-EXPD extends its chains for Viterbi only: the same labels as from scratch for every split,
// and no partition function to be had from such a chain.  Label counts below and above the
// steps' inline storage (16) and around the Viterbi step's vector width (4).
TEST(ChainState, ViterbiOnlyChainsDecodeAlike) {
  for (const std::size_t labels : {3u, 14u, 16u, 17u, 23u}) {
    const Dataset data = random_dataset(37, 12, 10, 8, labels, true);
    const Model model = random_model(data, 38, 2.0);
    for (std::size_t s = 0; s < data.sequence_count(); ++s) {
      const EncodedSequence seq = model.encode(data, s);
      const auto expected = model.tag(seq);
      ChainState full = start_chain(model), viterbi_only = start_chain(model);
      for (std::size_t t = 0; t <= seq.length(); ++t) {
        const EncodedSequence suffix = seq.slice(t, seq.length() - t);
        ASSERT_EQ(viterbi_from(model, viterbi_only, suffix), expected) << labels << " " << s << " " << t;
        ASSERT_EQ(viterbi_from(model, full, suffix), expected) << labels << " " << s << " " << t;
        if (t == seq.length()) break;
        full = extend(model, full, item_of(seq, t));
        viterbi_only = extend(model, viterbi_only, item_of(seq, t), ChainScores::viterbi);
        EXPECT_TRUE(viterbi_only.last()->forward.empty());
      }
      if (seq.length() == 0) continue;
      EXPECT_NEAR(full.prefix_log_partition(model), model.log_partition(seq), 1e-9);
      EXPECT_THROW(viterbi_only.prefix_log_partition(model), std::logic_error);
      EXPECT_THROW(extend(model, viterbi_only, item_of(seq, 0)), std::logic_error);
    }
  }
}
}  // namespace
}  // namespace explica::crf
