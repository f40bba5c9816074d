#pragma once
// Stage I/O: a stage reads a RecordSource<In> and writes a RecordSink<Out>, and never learns
// whether they are record files, DDS topics or memory.  Implementations: record_file_stream.hpp
// (files), memory_stream.hpp (tests, in-process chaining), pipelines' DDS transport.
#include <cstdint>
#include <optional>

namespace explica::formats {

template <class R>
class RecordSource {
 public:
  virtual ~RecordSource() = default;
  // Fills `record` with the next record; false at the (verified) end of the stream.
  virtual bool next(R& record) = 0;
  // Number of records, when the transport knows it in advance (progress display); else nullopt.
  virtual std::optional<std::uint64_t> size_hint() const { return std::nullopt; }
};

template <class R>
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void put(const R& record) = 0;
  // Marks the stream complete (a file is committed, a topic gets its end marker).  A sink
  // destroyed without close() leaves no complete output.
  virtual void close() = 0;
};

}  // namespace explica::formats
