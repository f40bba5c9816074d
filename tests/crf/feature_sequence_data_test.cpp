// Reading FeatureSequence records into a data set on two threads (one decodes, the caller interns;
// crf/feature_sequence_data.hpp) gives the data set one thread gives, and a failing source's
// exception reaches the caller after the records before it.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "crf/feature_sequence_data.hpp"
#include "formats/memory_stream.hpp"

namespace explica::crf {
namespace {

std::vector<formats::FeatureSequence> random_sequences(std::size_t count) {
  std::mt19937 rng(5);
  std::vector<formats::FeatureSequence> out(count);
  for (std::size_t s = 0; s < count; ++s) {
    out[s].sequence_id = "s" + std::to_string(s);
    out[s].group_id = "g" + std::to_string(s % 7);
    out[s].items.resize(1 + rng() % 6);
    for (auto& item : out[s].items) {
      item.label = "y" + std::to_string(rng() % 5);
      for (std::size_t k = 0; k < 1 + rng() % 5; ++k)
        item.attributes.push_back({"a" + std::to_string(rng() % 300), rng() % 4 == 0 ? 0.5 : 1.0});
    }
  }
  return out;
}

// Fails after `good` records.
class FailingSource final : public formats::RecordSource<formats::FeatureSequence> {
 public:
  FailingSource(std::vector<formats::FeatureSequence> records, std::size_t good)
      : records_(std::move(records)), good_(good) {}
  bool next(formats::FeatureSequence& r) override {
    if (next_ == good_) throw std::runtime_error("record " + std::to_string(next_) + " is corrupt");
    if (next_ == records_.size()) return false;
    r = records_[next_++];
    return true;
  }

 private:
  std::vector<formats::FeatureSequence> records_;
  std::size_t good_, next_ = 0;
};

TEST(FeatureSequenceData, TwoThreadsReadTheDataSetOneThreadReads) {
  const auto records = random_sequences(1000);  // many batches of 64, and a partial last one
  formats::VectorSource<formats::FeatureSequence> one(records), two(records);
  const Dataset a = read_feature_sequences(one, 1);
  const Dataset b = read_feature_sequences(two, 2);
  ASSERT_EQ(a.sequence_count(), b.sequence_count());
  ASSERT_EQ(a.item_count(), b.item_count());
  EXPECT_EQ(a.sequence_ids, b.sequence_ids);
  EXPECT_EQ(a.group_ids, b.group_ids);
  EXPECT_EQ(a.item_labels, b.item_labels);
  EXPECT_EQ(a.item_begin, b.item_begin);
  ASSERT_EQ(a.attributes.size(), b.attributes.size());
  for (std::uint32_t id = 0; id < a.attributes.size(); ++id) EXPECT_EQ(a.attributes.name(id), b.attributes.name(id));
  for (std::size_t i = 0; i < a.item_count(); ++i) {
    const auto x = a.item_attributes(i), y = b.item_attributes(i);
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_EQ(x[k].id, y[k].id);
      EXPECT_EQ(x[k].value, y[k].value);
    }
  }
  formats::VectorSource<formats::FeatureSequence> empty(std::vector<formats::FeatureSequence>{});
  EXPECT_EQ(read_feature_sequences(empty, 2).sequence_count(), 0u);
}

TEST(FeatureSequenceData, ASourceErrorReachesTheCallerOnTwoThreads) {
  for (const std::size_t good : {0, 63, 64, 200}) {
    FailingSource source(random_sequences(300), good);
    try {
      (void)read_feature_sequences(source, 2);
      ADD_FAILURE() << "no exception after " << good << " records";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "record " + std::to_string(good) + " is corrupt");
    }
  }
}

}  // namespace
}  // namespace explica::crf
