// Throughput of a record stream over DDS between two processes on loopback (Cyclone config:
// $CYCLONEDDS_URI, default formats/dds/cyclonedds-loopback.xml), ~1 KB records, printed
// beside the anchor figures, constants below measured with Cyclone DDS 0.10.2 (Debian 12) and its
// ddsperf on this kind of machine (2 cores).
//
//   build/tests/bench/dds_bench [--records N] [--bytes B] [--domain D]
//
// Two runs: raw payloads through DdsStreamWriter/Reader (the transport alone), and Problem
// records through DdsRecordSink/Source (plus encoding and decoding).  Receiver figures run from
// its first record to the verified end marker; sender figures from the first write to close()
// returning (every record acknowledged).  Peak RSS of each side shows whether memory stays flat.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "formats/binary_codec.hpp"
#include "formats/records.hpp"
#include "pipelines/dds/dds_record_stream.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "tests/bench/bench_command_line.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using explica::dds::DdsStreamOptions;

struct SideResult {
  double seconds = 0;
  std::uint64_t records = 0;
  std::uint64_t payload_bytes = 0;
  double cpu_seconds = 0;  // user + system of the whole process, discovery included
  long peak_rss_kb = 0;
  int ok = 0;
};

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
}

explica::formats::Problem problem_of_size(std::uint64_t i, std::size_t bytes) {
  explica::formats::Problem p;
  p.problem_id = "p" + std::to_string(i);
  p.group_id = "g" + std::to_string(i / 20);
  p.domain_name = "rover";
  p.seed = i;
  const std::size_t fixed = explica::formats::encode_record(p).size();
  p.problem_pddl.assign(bytes > fixed ? bytes - fixed : 0, 'x');
  return p;
}

SideResult receive(const DdsStreamOptions& options, bool typed) {
  SideResult r;
  Clock::time_point first{};
  if (typed) {
    explica::dds::DdsRecordSource<explica::formats::Problem> source(options);
    explica::formats::Problem p;
    while (source.next(p)) {
      if (r.records++ == 0) first = Clock::now();
      r.payload_bytes += p.problem_pddl.size();
    }
  } else {
    explica::dds::DdsStreamReader reader(options);
    reader.header();
    std::string_view payload;
    while (reader.next(payload)) {
      if (r.records++ == 0) first = Clock::now();
      r.payload_bytes += payload.size();
    }
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - first).count();
  r.cpu_seconds = cpu_seconds();
  r.peak_rss_kb = peak_rss_kb();
  r.ok = 1;
  return r;
}

SideResult send(const DdsStreamOptions& options, bool typed, std::uint64_t records, std::size_t bytes) {
  SideResult r;
  const double cpu_before = cpu_seconds();  // this process also ran the earlier runs
  if (typed) {
    explica::dds::DdsRecordSink<explica::formats::Problem> sink(options, "{}");
    std::vector<explica::formats::Problem> problems;  // built before timing: the codec is timed, not the builder
    for (std::uint64_t i = 0; i < 1000; ++i) problems.push_back(problem_of_size(i, bytes));
    const auto start = Clock::now();
    for (std::uint64_t i = 0; i < records; ++i) sink.put(problems[i % problems.size()]);
    sink.close();
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    r.payload_bytes = sink.end().payload_bytes;
  } else {
    explica::dds::DdsStreamWriter writer(options, explica::formats::header_for<explica::formats::Problem>("{}"));
    const std::string payload = explica::formats::encode_record(problem_of_size(0, bytes));
    const auto start = Clock::now();
    for (std::uint64_t i = 0; i < records; ++i) writer.write(payload);
    r.payload_bytes = writer.finish().payload_bytes;
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  }
  r.records = records;
  r.cpu_seconds = cpu_seconds() - cpu_before;
  r.peak_rss_kb = peak_rss_kb();
  r.ok = 1;
  return r;
}

void print_side(const char* side, const SideResult& r) {
  if (!r.ok) {
    fmt::print("  {:<9} FAILED\n", side);
    return;
  }
  fmt::print(
      "  {:<9} {:>9} records {:>7.3f} s wall  {:>8.1f} k records/s  {:>7.1f} MB/s  {:>6.2f} CPU s ({:.1f} us/record)  "
      "peak RSS {:>6.1f} MB\n",
      side, r.records, r.seconds, r.records / r.seconds / 1e3, r.payload_bytes / r.seconds / 1e6, r.cpu_seconds,
      r.cpu_seconds / r.records * 1e6, r.peak_rss_kb / 1024.0);
}

// The receiver runs in a child forked before this process touches DDS (Cyclone's threads do
// not survive fork); it reports through a pipe.
bool run(const char* title, bool typed, std::uint64_t records, std::size_t bytes, std::uint32_t domain) {
  DdsStreamOptions options;
  options.topic = typed ? "bench_typed" : "bench_raw";
  options.domain_id = domain;
  int fds[2];
  if (pipe(fds) != 0) return false;
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    SideResult r;
    try {
      r = receive(options, typed);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "receiver: %s\n", e.what());
    }
    [[maybe_unused]] auto n = write(fds[1], &r, sizeof r);
    _exit(r.ok ? 0 : 1);
  }
  close(fds[1]);
  SideResult sent;
  try {
    sent = send(options, typed, records, bytes);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sender: %s\n", e.what());
  }
  SideResult received;
  if (read(fds[0], &received, sizeof received) != static_cast<ssize_t>(sizeof received)) received.ok = 0;
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  fmt::print("{}\n", title);
  print_side("sender", sent);
  print_side("receiver", received);
  return sent.ok && received.ok;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t records = 100'000;
  std::size_t bytes = 1024;
  std::uint32_t domain = 1 + std::random_device{}() % 200;
  CLI::App app{
      "Throughput of a record stream over DDS between two processes on loopback (Cyclone config: "
      "$CYCLONEDDS_URI, default formats/dds/cyclonedds-loopback.xml), printed beside the anchor figures. Two runs: "
      "raw payloads through DdsStreamWriter/Reader (the transport alone), and Problem records through "
      "DdsRecordSink/Source (plus encoding and decoding). Receiver figures run from its first record to the "
      "verified end marker; sender figures from the first write to close() returning (every record "
      "acknowledged). Peak RSS of each side shows whether memory stays flat.",
      "dds_bench"};
  app.add_option("--records", records, "records per run")
      ->check(explica::bench::at_least<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--bytes", bytes, "approximate size of each record in bytes")
      ->check(explica::bench::at_least<std::size_t>(0))
      ->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id (default: random, 1-200)")
      ->check(CLI::Range(0u, explica::dds::kMaxDomainId));
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  explica::dds::ensure_cyclone_config();
  fmt::print("DDS record stream, two processes on loopback, {} records of {} bytes, domain {}, config {}\n", records,
             bytes, domain, std::getenv("CYCLONEDDS_URI"));
  bool ok = run("raw payloads (DdsStreamWriter -> DdsStreamReader: reliable, volatile, KEEP_ALL, one instance)", false,
                records, bytes, domain);
  ok = run("Problem records (DdsRecordSink -> DdsRecordSource: + binary codec encode/decode)", true, records, bytes,
           domain) && ok;
  fmt::print(
      "anchors (Cyclone DDS 0.10.2 and its ddsperf, Debian 12, 2 cores; ~1 KB, reliable, two processes):\n"
      "  volatile, one instance for the stream   63-73 k samples/s\n"
      "  volatile, one instance per sample       32-39 k samples/s\n"
      "  transient-local, KEEP_ALL               13-29 k samples/s\n"
      "  ddsperf, 1 KiB octet sequence           ~300 k samples/s\n");
  return ok ? 0 : 1;
}
