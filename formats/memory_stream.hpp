#pragma once
#include <vector>

#include "formats/record_stream.hpp"

namespace explica::formats {

template <class R>
class VectorSource final : public RecordSource<R> {
 public:
  explicit VectorSource(std::vector<R> records) : records_(std::move(records)) {}
  bool next(R& record) override {
    if (pos_ == records_.size()) return false;
    record = records_[pos_++];
    return true;
  }
  std::optional<std::uint64_t> size_hint() const override { return records_.size(); }

 private:
  std::vector<R> records_;
  std::size_t pos_ = 0;
};

template <class R>
class VectorSink final : public RecordSink<R> {
 public:
  void put(const R& record) override { records.push_back(record); }
  void close() override { closed = true; }
  std::vector<R> records;
  bool closed = false;
};

}  // namespace explica::formats
