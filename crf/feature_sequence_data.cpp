#include "crf/feature_sequence_data.hpp"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace explica::crf {

void add_feature_sequence(DatasetBuilder& builder, const formats::FeatureSequence& sequence) {
  std::vector<NamedAttribute> attributes;
  for (const auto& item : sequence.items) {
    attributes.clear();
    for (const auto& a : item.attributes) attributes.push_back({a.name, a.value});
    builder.add_item(attributes, item.label);
  }
  builder.end_sequence(sequence.sequence_id, sequence.group_id);
}

Dataset read_feature_sequences(formats::RecordSource<formats::FeatureSequence>& source, unsigned threads) {
  DatasetBuilder builder;
  if (threads < 2) {
    formats::FeatureSequence record;
    while (source.next(record)) add_feature_sequence(builder, record);
    return builder.finish();
  }
  // Batches of records go round: free -> the reader fills one -> filled -> the caller adds it.
  // Records are reused (their strings and vectors keep their capacity), so nothing is allocated
  // per record once the batches are warm.
  constexpr std::size_t kBatch = 64, kBatches = 4;
  struct Batch {
    std::vector<formats::FeatureSequence> records = std::vector<formats::FeatureSequence>(kBatch);
    std::size_t count = 0;
    bool last = false;
  };
  std::vector<Batch> batches(kBatches);
  std::deque<Batch*> free_batches, filled;
  for (auto& b : batches) free_batches.push_back(&b);
  std::mutex mutex;
  std::condition_variable changed;
  bool stop = false;
  std::exception_ptr failure;
  std::jthread reader([&] {
    for (bool more = true; more;) {
      Batch* batch = nullptr;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return stop || !free_batches.empty(); });
        if (stop) return;
        batch = free_batches.front();
        free_batches.pop_front();
      }
      batch->count = 0;
      try {
        while (batch->count < kBatch && (more = source.next(batch->records[batch->count]))) ++batch->count;
      } catch (...) {
        failure = std::current_exception();
        more = false;
      }
      batch->last = !more;
      {
        std::lock_guard lock(mutex);
        filled.push_back(batch);
      }
      changed.notify_all();
    }
  });
  try {
    for (bool last = false; !last;) {
      Batch* batch = nullptr;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return !filled.empty(); });
        batch = filled.front();
        filled.pop_front();
      }
      for (std::size_t i = 0; i < batch->count; ++i) add_feature_sequence(builder, batch->records[i]);
      last = batch->last;
      {
        std::lock_guard lock(mutex);
        free_batches.push_back(batch);
      }
      changed.notify_all();
    }
  } catch (...) {
    {
      std::lock_guard lock(mutex);
      stop = true;
    }
    changed.notify_all();
    throw;
  }
  reader.join();
  if (failure) std::rethrow_exception(failure);
  return builder.finish();
}

EncodedSequence encode_feature_sequence(const Model& model, const formats::FeatureSequence& sequence) {
  EncodedSequence out;
  std::vector<NamedAttribute> attributes;
  for (const auto& item : sequence.items) {
    attributes.clear();
    for (const auto& a : item.attributes) attributes.push_back({a.name, a.value});
    model.encode_item(attributes, out);
  }
  return out;
}

}  // namespace explica::crf
