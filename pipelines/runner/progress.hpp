#pragma once
// Progress of long stages on stderr, at most one line every two seconds, without touching the
// stage: the runner wraps the stage's sink in a ProgressSink.
#include <fmt/core.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "formats/record_stream.hpp"

namespace explica::pipelines {

class ProgressMeter {
 public:
  ProgressMeter(std::string label, std::optional<std::uint64_t> expected)
      : label_(std::move(label)), expected_(expected), start_(Clock::now()), last_(start_) {}

  void tick() {
    ++count_;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    if (expected_ && *expected_ > 0)
      fmt::print(stderr, "[{}] {}/{} records ({:.0f}%), {:.1f}/s\n", label_, count_, *expected_,
                 100.0 * double(count_) / double(*expected_), double(count_) / seconds);
    else
      fmt::print(stderr, "[{}] {} records, {:.1f}/s\n", label_, count_, double(count_) / seconds);
  }
  std::uint64_t count() const { return count_; }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  std::optional<std::uint64_t> expected_;
  Clock::time_point start_, last_;
  std::uint64_t count_ = 0;
};

template <class R>
class ProgressSink final : public formats::RecordSink<R> {
 public:
  ProgressSink(std::unique_ptr<formats::RecordSink<R>> inner, std::string label, std::optional<std::uint64_t> expected)
      : inner_(std::move(inner)), meter_(std::move(label), expected) {}
  void put(const R& record) override {
    inner_->put(record);
    meter_.tick();
  }
  void close() override { inner_->close(); }

 private:
  std::unique_ptr<formats::RecordSink<R>> inner_;
  ProgressMeter meter_;
};

}  // namespace explica::pipelines
