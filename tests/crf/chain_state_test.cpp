// Incremental decoding (ChainState) must equal from-scratch Viterbi on prefix + suffix.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <thread>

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

// FF-EXPD sums a step's state scores itself (from cached rows) and extends from the row:
// extend_scored on Model::item_scores of an item is extend on the item, bit for bit (Viterbi
// vectors, backpointers, forward vectors and scale).
TEST(ChainState, ExtendFromStateScoresEqualsExtendFromTheItemBitForBit) {
  for (const std::size_t labels : {3u, 14u, 17u}) {
    const Dataset data = random_dataset(41, 6, 10, 8, labels, true);
    const Model model = random_model(data, 42, 2.0);
    const std::size_t L = model.label_count();
    std::vector<double> row(L);
    for (std::size_t s = 0; s < data.sequence_count(); ++s) {
      const EncodedSequence seq = model.encode(data, s);
      for (const ChainScores what : {ChainScores::viterbi_and_forward, ChainScores::viterbi}) {
        ChainState a = start_chain(model), b = start_chain(model);
        for (std::size_t t = 0; t < seq.length(); ++t) {
          const auto item = item_of(seq, t);
          a = extend(model, a, item, what);
          model.item_scores(item, row);
          b = extend_scored(model, b, row, what);
          const ChainStep &x = *a.last(), &y = *b.last();
          ASSERT_EQ(x.length, y.length);
          for (std::size_t j = 0; j < L; ++j) {
            EXPECT_EQ(std::bit_cast<std::uint64_t>(x.viterbi()[j]), std::bit_cast<std::uint64_t>(y.viterbi()[j]));
            if (t > 0) {
              EXPECT_EQ(x.backpointers()[j], y.backpointers()[j]);
            }
          }
          ASSERT_EQ(x.forward.size(), y.forward.size());
          for (std::size_t j = 0; j < x.forward.size(); ++j)
            EXPECT_EQ(std::bit_cast<std::uint64_t>(x.forward[j]), std::bit_cast<std::uint64_t>(y.forward[j]));
          EXPECT_EQ(std::bit_cast<std::uint64_t>(x.log_forward_scale), std::bit_cast<std::uint64_t>(y.log_forward_scale));
        }
      }
    }
    EXPECT_THROW(extend_scored(model, start_chain(model), std::span<const double>(row.data(), L - 1)),
                 std::invalid_argument);
  }
}
// FF-EXPD's chain steps and node data come from RecycledAllocator: a freed block is the next one
// handed out (still in cache), blocks of other sizes never mix, and a block freed on another
// thread is memory like any other.
TEST(ChainState, RecycledAllocatorReusesTheBlockFreedLastOfItsSize) {
  struct Small { double a[3]; };
  struct Large { double a[40]; };
  RecycledAllocator<Small> small;
  RecycledAllocator<Large> large;
  Small* s1 = small.allocate(1);
  Large* l1 = large.allocate(1);
  small.deallocate(s1, 1);
  Large* l2 = large.allocate(1);
  EXPECT_NE(static_cast<void*>(l2), static_cast<void*>(s1));  // not the small block
  Small* s2 = small.allocate(1);
  EXPECT_EQ(s2, s1);
  Small* many = small.allocate(4);  // arrays bypass the lists
  small.deallocate(many, 4);
  std::thread([&] {
    RecycledAllocator<Large>{}.deallocate(l1, 1);
    Large* l3 = RecycledAllocator<Large>{}.allocate(1);
    EXPECT_EQ(l3, l1);
    RecycledAllocator<Large>{}.deallocate(l3, 1);
  }).join();
  large.deallocate(l2, 1);
  small.deallocate(s2, 1);
  // Shared states built from it outlive nothing they need: extend, drop, extend again.
  const Dataset data = random_dataset(43, 2, 6, 5, 3, false);
  const Model model = random_model(data, 44, 1.0);
  const EncodedSequence seq = model.encode(data, 0);
  const auto expected = model.tag(seq);
  for (int round = 0; round < 3; ++round) {
    ChainState chain = start_chain(model);
    for (std::size_t t = 0; t < seq.length(); ++t) chain = extend(model, chain, item_of(seq, t), ChainScores::viterbi);
    EXPECT_EQ(viterbi_from(model, chain, seq.slice(seq.length(), 0)), expected);
  }
}
}  // namespace
}  // namespace explica::crf
