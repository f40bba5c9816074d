// DdsRecordSink / DdsRecordSource in one process (two participants, one domain): round trip,
// batching (boundaries at odd sizes, a record above the batch limit, a slow producer flushed by
// the latency bound), reordering and duplicate dropping within and across batches, and every
// way a stream must fail instead of being accepted as a prefix.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>

#include "formats/binary_codec.hpp"
#include "formats/content_hash.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/dds/dds_record_stream.hpp"
#include "pipelines/dds/dds_topics.hpp"

namespace explica::dds {
namespace {

namespace fs = std::filesystem;
using formats::Problem;

Problem make_problem(int i) {
  Problem p;
  p.problem_id = "rover-" + std::to_string(i);
  p.group_id = "g" + std::to_string(i / 5);
  p.domain_name = "rover";
  p.domain_pddl = "(define (domain rover) (:requirements :strips))";
  p.problem_pddl = std::string(static_cast<std::size_t>(50 + i % 200), 'x');
  p.public_goal = {"(stored l3)"};
  p.hidden_goal = {"(visited l" + std::to_string(i % 16) + ")"};
  p.seed = static_cast<std::uint64_t>(i);
  return p;
}

std::uint32_t random_domain() { return 1 + std::random_device{}() % 200; }

DdsStreamOptions options_for(const std::string& topic) {
  DdsStreamOptions options;
  options.topic = topic;
  options.domain_id = random_domain();
  options.discovery_timeout = std::chrono::seconds(10);
  options.ack_timeout = std::chrono::seconds(10);
  return options;
}

class DdsRecordStream : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string config = std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml";
    ::setenv("CYCLONEDDS_URI", config.c_str(), 1);
  }
};

// The content hash a record file of these records would carry.
std::string file_content_hash(const std::vector<Problem>& problems) {
  const fs::path path = fs::temp_directory_path() / ("explica-dds-hash-" + std::to_string(::getpid()) + ".rec");
  formats::RecordFileSink<Problem> sink(path, "{}");
  for (const auto& p : problems) sink.put(p);
  sink.close();
  const std::string hash = sink.footer().content_hash;
  fs::remove(path);
  return hash;
}

TEST_F(DdsRecordStream, SinkToSourceRoundTripsEveryRecordInOrder) {
  std::vector<Problem> sent;
  for (int i = 0; i < 700; ++i) sent.push_back(make_problem(i));
  const auto options = options_for("roundtrip");
  formats::FileFooter sink_end;
  std::exception_ptr writer_error;
  std::thread writer([&] {
    try {
      DdsRecordSink<Problem> sink(options, R"({"stage":"generate"})");
      for (const auto& p : sent) sink.put(p);
      sink.close();
      sink_end = sink.end();
    } catch (...) {
      writer_error = std::current_exception();
    }
  });
  DdsRecordSource<Problem> source(options);
  EXPECT_EQ(source.header().parameters, R"({"stage":"generate"})");
  std::vector<Problem> received;
  Problem p;
  while (source.next(p)) received.push_back(p);
  writer.join();
  if (writer_error) std::rethrow_exception(writer_error);
  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i)
    ASSERT_EQ(formats::encode_record(received[i]), formats::encode_record(sent[i])) << "record " << i;
  EXPECT_EQ(source.end().record_count, sent.size());
  EXPECT_EQ(source.end().content_hash, file_content_hash(sent));
  EXPECT_EQ(sink_end.content_hash, source.end().content_hash);
  EXPECT_EQ(source.duplicates_dropped(), 0u);
}

// Publishes hand-made samples with the transport's own topics and QoS, the way a restarted or
// faulty writer would.
class RawStreamWriter {
 public:
  explicit RawStreamWriter(const DdsStreamOptions& options) : options_(options), participant_(options.domain_id) {
    topics_ = create_stream_topics(participant_.handle(), options.topic);
    control_ = create_control_writer(participant_.handle(), topics_.control);
    data_ = create_data_writer(participant_.handle(), topics_.data);
    for (int i = 0; i < 1000 && matched() == 0; ++i) dds_sleepfor(DDS_MSECS(10));
    if (matched() == 0) throw std::runtime_error("no reader matched the raw writer");
  }
  void header(std::uint64_t schema_hash = formats::schema_hash<Problem>()) {
    header_ = formats::header_for<Problem>("{}");
    header_.schema_hash = schema_hash;
    publish_control(control_, header_sample(options_.stream_key(), header_), std::chrono::seconds(10), "header");
  }
  // One batch of consecutive records from `first`, framed as the writer frames them.
  void batch(std::uint64_t first, const std::vector<std::string>& payloads,
             std::uint64_t schema_hash = formats::schema_hash<Problem>()) {
    std::string frames;
    for (const auto& payload : payloads) {
      const auto length = static_cast<std::uint32_t>(payload.size());
      frames.append(reinterpret_cast<const char*>(&length), sizeof length);
      frames += payload;
    }
    raw_batch(first, static_cast<std::uint32_t>(payloads.size()), frames, schema_hash);
  }
  void record(std::uint64_t index, const std::string& payload, std::uint64_t schema_hash = formats::schema_hash<Problem>()) {
    batch(index, {payload}, schema_hash);
  }
  // A batch sample exactly as given, well formed or not.
  void raw_batch(std::uint64_t first, std::uint32_t count, const std::string& frames,
                 std::uint64_t schema_hash = formats::schema_hash<Problem>()) {
    explica_dds_RecordBatch sample{};
    sample.stream = const_cast<char*>(options_.stream_key().c_str());
    sample.first_index = first;
    sample.schema_hash = schema_hash;
    sample.record_count = count;
    sample.records._buffer = reinterpret_cast<std::uint8_t*>(const_cast<char*>(frames.data()));
    sample.records._length = sample.records._maximum = static_cast<std::uint32_t>(frames.size());
    checked(dds_write(data_, &sample), "raw write");
  }
  void flush() { wait_for_acks(data_, std::chrono::seconds(10), "raw records"); }
  void end(std::uint64_t count, std::uint64_t payload_bytes, const std::string& content_hash) {
    flush();
    end_.record_count = count;
    end_.payload_bytes = payload_bytes;
    end_.content_hash = content_hash;
    publish_control(control_, end_sample(options_.stream_key(), end_), std::chrono::seconds(10), "end");
  }

 private:
  std::uint32_t matched() {
    dds_publication_matched_status_t a{}, b{};
    dds_get_publication_matched_status(data_, &a);
    dds_get_publication_matched_status(control_, &b);
    return std::min(a.current_count, b.current_count);
  }
  DdsStreamOptions options_;
  Participant participant_;
  StreamTopics topics_;
  dds_entity_t control_ = 0, data_ = 0;
  formats::FileHeader header_;
  formats::FileFooter end_;
};

struct Expected {
  std::string hash;
  std::uint64_t bytes = 0;
};
Expected expected_for(const std::vector<std::string>& payloads) {
  formats::ContentHasher hasher;
  Expected e;
  for (const auto& p : payloads) {
    const auto n = static_cast<std::uint32_t>(p.size());
    hasher.update(&n, sizeof n);
    hasher.update(p);
    e.bytes += p.size();
  }
  e.hash = hasher.hex_digest();
  return e;
}

// Runs `publish` on a thread against a source on the main thread; returns what was read, and
// rethrows what the source threw.
template <class Publish>
std::vector<Problem> read_while(const DdsStreamOptions& options, Publish publish, std::uint64_t* duplicates = nullptr) {
  DdsStreamReader reader(options);  // matched before the raw writer publishes anything
  std::exception_ptr writer_error;
  std::thread writer([&] {
    try {
      publish();
    } catch (...) {
      writer_error = std::current_exception();
    }
  });
  std::vector<Problem> received;
  try {
    check_stream_header<Problem>(reader.header(), options);
    std::string_view payload;
    while (reader.next(payload)) received.push_back(formats::decode_record<Problem>(payload));
  } catch (...) {
    writer.join();
    throw;
  }
  writer.join();
  if (writer_error) std::rethrow_exception(writer_error);
  if (duplicates) *duplicates = reader.duplicates_dropped();
  return received;
}

TEST_F(DdsRecordStream, ReordersAndDropsDuplicatesOfARepeatedHistory) {
  const auto options = options_for("duplicates");
  std::vector<std::string> payloads;
  for (int i = 0; i < 5; ++i) payloads.push_back(formats::encode_record(make_problem(i)));
  const Expected expected = expected_for(payloads);
  std::uint64_t duplicates = 0;
  const auto received = read_while(
      options,
      [&] {
        RawStreamWriter raw(options);
        raw.header();
        for (std::uint64_t index : {0, 1, 1, 3, 2, 0, 4, 3}) raw.record(index, payloads[index]);
        raw.end(5, expected.bytes, expected.hash);
      },
      &duplicates);
  ASSERT_EQ(received.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(received[static_cast<std::size_t>(i)].problem_id, "rover-" + std::to_string(i));
  // 1, 0 and the last 3 repeat; the trailing 3 comes after record 4, so a reader that already
  // holds all five records and the end marker may finish before it arrives.
  EXPECT_GE(duplicates, 2u);
  EXPECT_LE(duplicates, 3u);
}

TEST_F(DdsRecordStream, EndMarkerWithAnotherContentHashIsAnError) {
  const auto options = options_for("badhash");
  std::vector<std::string> payloads = {formats::encode_record(make_problem(0)), formats::encode_record(make_problem(1))};
  Expected expected = expected_for(payloads);
  expected.hash[0] = expected.hash[0] == '0' ? '1' : '0';
  try {
    read_while(options, [&] {
      RawStreamWriter raw(options);
      raw.header();
      raw.record(0, payloads[0]);
      raw.record(1, payloads[1]);
      raw.end(2, expected.bytes, expected.hash);
    });
    FAIL() << "a stream whose content hash differs from its end marker was accepted";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("end marker mismatch"), std::string::npos) << e.what();
  }
}

TEST_F(DdsRecordStream, StreamOfAnUnknownSchemaIsRefused) {
  const auto options = options_for("badschema");
  try {
    read_while(options, [&] {
      RawStreamWriter raw(options);
      raw.header(formats::schema_hash<Problem>() ^ 1);
    });
    FAIL() << "a stream with an unknown schema hash was accepted";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("this reader expects Problem"), std::string::npos) << e.what();
  }
}

TEST_F(DdsRecordStream, RecordWithAnotherSchemaHashThanTheHeaderIsAnError) {
  const auto options = options_for("mixedschema");
  try {
    read_while(options, [&] {
      RawStreamWriter raw(options);
      raw.header();
      raw.record(0, formats::encode_record(make_problem(0)), 42);
      raw.end(1, 0, "");
    });
    FAIL() << "a record of another schema was accepted";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("carries schema hash"), std::string::npos) << e.what();
  }
}

TEST_F(DdsRecordStream, WriterThatLeavesBeforeItsEndMarkerIsAnError) {
  const auto options = options_for("vanished");
  try {
    read_while(options, [&] {
      RawStreamWriter raw(options);
      raw.header();
      for (std::uint64_t i = 0; i < 3; ++i) raw.record(i, formats::encode_record(make_problem(static_cast<int>(i))));
      raw.flush();  // then the participant is deleted without an end marker
    });
    FAIL() << "a stream without an end marker was accepted";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("vanished after"), std::string::npos) << e.what();
  }
}

TEST_F(DdsRecordStream, SinkWithoutItsReadersGivesUpAfterTheTimeout) {
  auto options = options_for("lonely");
  options.discovery_timeout = std::chrono::milliseconds(300);
  try {
    DdsRecordSink<Problem> sink(options, "{}");
    FAIL() << "a sink published without its reader";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("0 of 1 readers matched"), std::string::npos) << e.what();
  }
}

// Sends `payloads` through DdsStreamWriter -> DdsStreamReader with these batch options;
// returns what the reader delivered and how many DDS samples the writer sent.
struct Transfer {
  std::vector<std::string> received;
  std::uint64_t batches = 0;
  formats::FileFooter writer_end, reader_end;
};
Transfer transfer(DdsStreamOptions options, const std::vector<std::string>& payloads) {
  Transfer t;
  DdsStreamReader reader(options);
  std::exception_ptr writer_error;
  std::thread writer([&] {
    try {
      DdsStreamWriter w(options, formats::header_for<Problem>("{}"));
      for (const auto& p : payloads) w.write(p);
      t.writer_end = w.finish();
      t.batches = w.batches_sent();
    } catch (...) {
      writer_error = std::current_exception();
    }
  });
  try {
    reader.header();
    std::string_view payload;
    while (reader.next(payload)) t.received.emplace_back(payload);
    t.reader_end = reader.end();
  } catch (...) {
    writer.join();
    throw;
  }
  writer.join();
  if (writer_error) std::rethrow_exception(writer_error);
  return t;
}

// The batches the byte bound alone makes: a record joins the batch unless its frame (4 +
// payload bytes) would take it past `limit`; a batch at or past the limit leaves at once.
std::uint64_t batches_by_bytes(const std::vector<std::string>& payloads, std::uint32_t limit) {
  std::uint64_t batches = 0;
  std::size_t size = 0;
  for (const auto& p : payloads) {
    const std::size_t frame = 4 + p.size();
    if (size > 0 && size + frame > limit) {
      ++batches;
      size = 0;
    }
    size += frame;
    if (size >= limit) {
      ++batches;
      size = 0;
    }
  }
  return batches + (size > 0 ? 1 : 0);
}

TEST_F(DdsRecordStream, BatchesOfOddSizesCarryTheSameBytesAndTheSameContentHash) {
  // Records of 0..1,300 bytes in an irregular pattern, and one of 5,000 bytes: larger than
  // every batch limit below, so it travels as a batch of its own.
  std::vector<std::string> payloads;
  for (int i = 0; i < 400; ++i) {
    std::string p(static_cast<std::size_t>((i * 37) % 1301), '\0');
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<char>((i + 3 * k) & 0xff);
    payloads.push_back(std::move(p));
  }
  payloads.insert(payloads.begin() + 150, std::string(5000, 'L'));
  const Expected expected = expected_for(payloads);
  for (const std::uint32_t limit : {1u, 97u, 1000u, 4099u}) {
    SCOPED_TRACE("batch_bytes " + std::to_string(limit));
    auto options = options_for("odd" + std::to_string(limit));
    options.batch_bytes = limit;
    options.batch_latency = std::chrono::seconds(10);  // only the byte bound and finish() flush
    const Transfer t = transfer(options, payloads);
    ASSERT_EQ(t.received.size(), payloads.size());
    for (std::size_t i = 0; i < payloads.size(); ++i) ASSERT_EQ(t.received[i], payloads[i]) << "record " << i;
    EXPECT_EQ(t.reader_end.content_hash, expected.hash);
    EXPECT_EQ(t.writer_end.content_hash, expected.hash);
    EXPECT_EQ(t.reader_end.payload_bytes, expected.bytes);
    EXPECT_EQ(t.batches, batches_by_bytes(payloads, limit));
    if (limit == 1) {
      EXPECT_EQ(t.batches, payloads.size());
    }
    if (limit == 4099) {
      EXPECT_LT(t.batches, payloads.size() / 4);  // several records per sample
    }
  }
}

TEST_F(DdsRecordStream, RecordsOfASlowWriterArriveByTheLatencyFlush) {
  // The writer writes record i+1 only after the reader has received record i, so every record
  // must leave by the latency flush: the batch limit is never reached and finish() comes last.
  auto options = options_for("slow");
  options.batch_bytes = 1 << 20;
  options.batch_latency = std::chrono::milliseconds(20);
  constexpr int kRecords = 5;
  std::atomic<int> received{0};
  std::atomic<bool> stalled{false};
  std::uint64_t batches = 0;
  DdsStreamReader reader(options);
  std::thread writer([&] {
    try {
      DdsStreamWriter w(options, formats::header_for<Problem>("{}"));
      for (int i = 0; i < kRecords; ++i) {
        w.write(formats::encode_record(make_problem(i)));
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (received.load() <= i && std::chrono::steady_clock::now() < deadline)
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        if (received.load() <= i) stalled = true;
      }
      w.finish();
      batches = w.batches_sent();
    } catch (...) {
      stalled = true;
    }
  });
  reader.header();
  std::string_view payload;
  std::vector<std::string> ids;
  while (reader.next(payload)) {
    ids.push_back(formats::decode_record<Problem>(payload).problem_id);
    ++received;
  }
  writer.join();
  EXPECT_FALSE(stalled) << "a record waited for its successor instead of leaving after the latency";
  ASSERT_EQ(ids.size(), static_cast<std::size_t>(kRecords));
  for (int i = 0; i < kRecords; ++i) EXPECT_EQ(ids[static_cast<std::size_t>(i)], "rover-" + std::to_string(i));
  EXPECT_EQ(batches, static_cast<std::uint64_t>(kRecords));  // each one alone, by the flush
}

TEST_F(DdsRecordStream, ReordersAndDropsDuplicatesAcrossBatches) {
  const auto options = options_for("batchdups");
  std::vector<std::string> payloads;
  for (int i = 0; i < 8; ++i) payloads.push_back(formats::encode_record(make_problem(i)));
  const Expected expected = expected_for(payloads);
  const auto slice = [&](std::size_t from, std::size_t to) {
    return std::vector<std::string>(payloads.begin() + static_cast<std::ptrdiff_t>(from),
                                    payloads.begin() + static_cast<std::ptrdiff_t>(to));
  };
  std::uint64_t duplicates = 0;
  const auto received = read_while(
      options,
      [&] {
        RawStreamWriter raw(options);
        raw.header();
        raw.batch(0, slice(0, 3));  // 0 1 2
        raw.batch(5, slice(5, 7));  // 5 6: ahead of 3, held back
        raw.batch(2, slice(2, 5));  // 2 (again) 3 4: overlaps the first batch
        raw.batch(0, slice(0, 7));  // 0..6 again, cut another way (a restarted writer)
        raw.batch(6, slice(6, 8));  // 6 (again) 7
        raw.end(8, expected.bytes, expected.hash);
      },
      &duplicates);
  ASSERT_EQ(received.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(received[static_cast<std::size_t>(i)].problem_id, "rover-" + std::to_string(i));
  // Record 7 arrives last, so every repeated record before it is seen: 2, 0..6, 6.
  EXPECT_EQ(duplicates, 9u);
}

TEST_F(DdsRecordStream, BatchWhoseFramesDoNotMatchItsCountIsAnError) {
  const auto options = options_for("malformed");
  try {
    read_while(options, [&] {
      RawStreamWriter raw(options);
      raw.header();
      std::string frames;
      for (int i = 0; i < 2; ++i) {
        const std::string payload = formats::encode_record(make_problem(i));
        const auto length = static_cast<std::uint32_t>(payload.size());
        frames.append(reinterpret_cast<const char*>(&length), sizeof length);
        frames += payload;
      }
      raw.raw_batch(0, 3, frames);  // says three records, holds two
      raw.end(3, 0, "");
    });
    FAIL() << "a batch holding fewer records than it announced was accepted";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("is malformed"), std::string::npos) << e.what();
  }
}

TEST_F(DdsRecordStream, BatchOptionsOutOfRangeAreRefused) {
  auto options = options_for("badbatch");
  options.batch_bytes = 0;
  EXPECT_THROW(check_batch_options(options), DdsTransportError);
  options.batch_bytes = kMaxBatchBytes + 1;
  EXPECT_THROW(check_batch_options(options), DdsTransportError);
  options.batch_bytes = 1;
  options.batch_latency = std::chrono::microseconds(-1);
  EXPECT_THROW(check_batch_options(options), DdsTransportError);
  options.batch_latency = std::chrono::microseconds(0);
  EXPECT_NO_THROW(check_batch_options(options));
}

// A peer of another stream layout: the control topic as this build has it, the data topic
// under the same name but another type (explica before batching published RecordSample there;
// StreamControl stands in for any type that is not RecordBatch).
class OtherLayoutPeer {
 public:
  OtherLayoutPeer(const DdsStreamOptions& options, bool writer) : participant_(options.domain_id) {
    const dds_entity_t pp = participant_.handle();
    const std::string control = control_topic_name(options.topic);
    const dds_entity_t control_topic =
        checked(dds_create_topic(pp, &explica_dds_StreamControl_desc, control.c_str(), nullptr, nullptr), "control");
    const dds_entity_t data_topic = checked(
        dds_create_topic(pp, &explica_dds_StreamControl_desc, options.topic.c_str(), nullptr, nullptr), "data");
    if (writer) {
      create_control_writer(pp, control_topic);
      create_data_writer(pp, data_topic);
    } else {
      create_control_reader(pp, control_topic);
      create_data_reader(pp, data_topic);
    }
  }

 private:
  Participant participant_;
};

TEST_F(DdsRecordStream, WriterOfAnotherLayoutIsNamedByTheReader) {
  auto options = options_for("layout_reader");
  options.discovery_timeout = std::chrono::milliseconds(1500);
  DdsStreamReader reader(options);
  OtherLayoutPeer peer(options, /*writer=*/true);
  try {
    reader.header();
    FAIL() << "a reader found a header no writer sent";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("joined the control topic but not the data topic"), std::string::npos)
        << e.what();
  }
}

TEST_F(DdsRecordStream, ReaderOfAnotherLayoutIsNamedByTheWriter) {
  auto options = options_for("layout_writer");
  options.discovery_timeout = std::chrono::milliseconds(1500);
  OtherLayoutPeer peer(options, /*writer=*/false);
  try {
    DdsStreamWriter writer(options, formats::header_for<Problem>("{}"));
    FAIL() << "a writer started a stream for a reader that cannot decode it";
  } catch (const DdsTransportError& e) {
    EXPECT_NE(std::string(e.what()).find("joined the control topic but not the data topic"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace explica::dds
