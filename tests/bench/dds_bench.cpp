// Throughput of a record stream over DDS between two processes on loopback (Cyclone config:
// $CYCLONEDDS_URI, default formats/dds/cyclonedds-loopback.xml), for 1 KiB and 100-byte
// records, printed beside ddsperf (Debian's cyclonedds-tools) run by this benchmark on the same
// config: `ddsperf -D 8 pub size S` against a `ddsperf sub` process on a random domain, its
// samples/s taken as the samples the subscriber counted over the publisher's 8 s.  Without
// ddsperf on PATH it prints the anchor measured with it (Cyclone 0.10.2, issue 17) instead.
//
//   build/tests/bench/dds_bench [--records N] [--bytes B]... [--batch-bytes B]
//                               [--batch-latency-ms MS] [--ddsperf-seconds S] [--domain D]
//                               [--secure]
//
// --secure (issue 13): each size's raw run again with DDS Security on both processes (a scratch
// key folder made with pipelines/security, two peers; governance: discovery, liveliness and
// data encrypted, submessages signed), and a one-way latency run with and without it: records
// one at a time (no batching) every 2 ms, each carrying the sender's CLOCK_MONOTONIC time, the
// receiver's median, 99th percentile and worst delay.  The typed run stays plain (it adds only
// the codec, the same with or without security).
//
// Two runs per size: raw payloads through DdsStreamWriter/Reader (the transport alone), and
// Problem records through DdsRecordSink/Source (plus encoding and decoding).  Receiver figures
// run from its first record to the verified end marker; sender figures from the first write to
// close() returning (every record acknowledged).  CPU seconds are each process's user + system
// time, the figure to compare on a loaded machine; peak RSS shows whether memory stays flat.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/core.h>

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "formats/binary_codec.hpp"
#include "formats/records.hpp"
#include "pipelines/dds/dds_record_stream.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/security/key_folder.hpp"
#include "pipelines/security/secure_participant.hpp"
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
  std::uint64_t batches = 0;  // DDS samples the sender wrote (raw run only; 0 = not known)
  // Latency runs (receiver): one-way delay of each record, microseconds.
  double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;
  int ok = 0;
};

// Latency runs: records of this many bytes, one every kLatencyInterval, timestamped.
constexpr std::size_t kLatencyBytes = 100;
constexpr auto kLatencyInterval = std::chrono::milliseconds(2);

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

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

SideResult receive_latency(const DdsStreamOptions& options) {
  SideResult r;
  explica::dds::DdsStreamReader reader(options);
  reader.header();
  std::string_view payload;
  std::vector<double> delays;
  const auto first = Clock::now();
  while (reader.next(payload)) {
    std::int64_t sent = 0;
    std::memcpy(&sent, payload.data(), sizeof sent);
    delays.push_back(static_cast<double>(monotonic_ns() - sent) / 1e3);
    r.payload_bytes += payload.size();
  }
  r.records = delays.size();
  r.seconds = std::chrono::duration<double>(Clock::now() - first).count();
  if (!delays.empty()) {
    std::sort(delays.begin(), delays.end());
    r.latency_p50_us = delays[delays.size() / 2];
    r.latency_p99_us = delays[std::min(delays.size() - 1, delays.size() * 99 / 100)];
    r.latency_max_us = delays.back();
  }
  r.cpu_seconds = cpu_seconds();
  r.peak_rss_kb = peak_rss_kb();
  r.ok = 1;
  return r;
}

SideResult send_latency(const DdsStreamOptions& options, std::uint64_t records) {
  SideResult r;
  explica::dds::DdsStreamWriter writer(options, explica::formats::header_for<explica::formats::Problem>("{}"));
  std::string payload(kLatencyBytes, 'x');
  const auto start = Clock::now();
  for (std::uint64_t i = 0; i < records; ++i) {
    std::this_thread::sleep_until(start + kLatencyInterval * i);
    const std::int64_t now = monotonic_ns();
    std::memcpy(payload.data(), &now, sizeof now);
    writer.write(payload);
  }
  r.payload_bytes = writer.finish().payload_bytes;
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.records = records;
  r.ok = 1;
  return r;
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
    r.batches = writer.batches_sent();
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
  if (r.batches > 0)
    fmt::print("  {:<9} {:>9} DDS samples ({:.1f} records per sample)\n", "", r.batches,
               static_cast<double>(r.records) / static_cast<double>(r.batches));
}

// The receiver runs in a child forked before this process touches DDS (Cyclone's threads do
// not survive fork); it reports through a pipe.
// Returns the receiver's records/s (0 when the run failed).
enum class Mode { Raw, Typed, Latency };

// DDS Security of the two processes (--secure): each its own identity; empty = plain.
struct Identities {
  std::vector<std::pair<std::string, std::string>> sender, receiver;
};

double run(const char* title, bool typed, std::uint64_t records, std::size_t bytes, const DdsStreamOptions& base,
           const Identities& identities = {}, Mode mode_in = Mode::Raw, SideResult* receiver_result = nullptr,
           SideResult* sender_result = nullptr) {
  const Mode mode = typed ? Mode::Typed : mode_in;
  DdsStreamOptions options = base;
  const char* kind = mode == Mode::Typed ? "bench_typed" : mode == Mode::Raw ? "bench_raw" : "bench_latency";
  options.topic = fmt::format("{}_{}{}", kind, bytes, identities.sender.empty() ? "" : "_secure");
  if (mode == Mode::Latency) options.batch_latency = std::chrono::microseconds(0);
  int fds[2];
  if (pipe(fds) != 0) return false;
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    SideResult r;
    try {
      DdsStreamOptions mine = options;
      mine.participant_properties = identities.receiver;
      r = mode == Mode::Latency ? receive_latency(mine) : receive(mine, typed);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "receiver: %s\n", e.what());
    }
    [[maybe_unused]] auto n = write(fds[1], &r, sizeof r);
    _exit(r.ok ? 0 : 1);
  }
  close(fds[1]);
  SideResult sent;
  try {
    DdsStreamOptions mine = options;
    mine.participant_properties = identities.sender;
    sent = mode == Mode::Latency ? send_latency(mine, records) : send(mine, typed, records, bytes);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sender: %s\n", e.what());
  }
  SideResult received;
  if (read(fds[0], &received, sizeof received) != static_cast<ssize_t>(sizeof received)) received.ok = 0;
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  fmt::print("{}\n", title);
  if (mode == Mode::Latency) {
    if (received.ok)
      fmt::print("  receiver  {} records, one-way latency median {:.0f} us, p99 {:.0f} us, worst {:.0f} us\n",
                 received.records, received.latency_p50_us, received.latency_p99_us, received.latency_max_us);
    else
      fmt::print("  FAILED\n");
  } else {
    print_side("sender", sent);
    print_side("receiver", received);
  }
  if (receiver_result) *receiver_result = received;
  if (sender_result) *sender_result = sent;
  return sent.ok && received.ok ? static_cast<double>(received.records) / received.seconds : 0.0;
}

// ddsperf's samples/s: a subscriber process, then a publisher of `seconds`; the figure is the
// subscriber's last "total" count over those seconds (discovery included, as in the anchor).
struct DdsperfResult {
  double samples_per_second = 0;
  double peak_per_second = 0;  // the best one-second "rate ... kS/s" line
  std::uint64_t total = 0;
};

std::optional<std::string> find_on_path(const char* program) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string rest = path;
  while (!rest.empty()) {
    const auto colon = rest.find(':');
    const std::string dir = rest.substr(0, colon);
    rest = colon == std::string::npos ? "" : rest.substr(colon + 1);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// Runs `program` with its stdout into stdout_fd (-1: discarded) and its stderr discarded.
pid_t spawn(const std::string& program, const std::vector<std::string>& arguments, int stdout_fd) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(stdout_fd >= 0 ? stdout_fd : null, STDOUT_FILENO);
    if (null >= 0) dup2(null, STDERR_FILENO);
    std::vector<char*> argv{const_cast<char*>(program.c_str())};
    for (const auto& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

std::optional<DdsperfResult> run_ddsperf(const std::string& ddsperf, std::size_t bytes, int seconds,
                                         std::uint32_t domain) {
  char path[] = "/tmp/explica-ddsperf-sub-XXXXXX";
  const int out = mkstemp(path);
  if (out < 0) return std::nullopt;
  const std::string domain_text = std::to_string(domain);
  const pid_t sub = spawn(ddsperf, {"-i", domain_text, "-D", std::to_string(seconds + 5), "sub"}, out);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t pub = spawn(
      ddsperf, {"-i", domain_text, "-D", std::to_string(seconds), "pub", "size", std::to_string(bytes)}, -1);
  int status = 0;
  waitpid(pub, &status, 0);
  const bool pub_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the subscriber prints once a second
  kill(sub, SIGTERM);
  waitpid(sub, nullptr, 0);
  close(out);
  DdsperfResult result;
  if (FILE* f = std::fopen(path, "r")) {
    char line[1024];
    while (std::fgets(line, sizeof line, f)) {
      // [pid] 4.017  size 1024 total 127917 lost 0 delta 117251 lost 0 rate 118.04 kS/s ...
      const char* total = std::strstr(line, " total ");
      const char* rate = std::strstr(line, " rate ");
      if (!total || !std::strstr(line, " size ")) continue;
      unsigned long long n = 0;
      if (std::sscanf(total, " total %llu", &n) == 1) result.total = n;
      double k = 0;
      if (rate && std::sscanf(rate, " rate %lf", &k) == 1) result.peak_per_second = std::max(result.peak_per_second, k * 1e3);
    }
    std::fclose(f);
  }
  std::remove(path);
  if (!pub_ok || result.total == 0) return std::nullopt;
  result.samples_per_second = static_cast<double>(result.total) / seconds;
  return result;
}

}  // namespace

// ddsperf (Cyclone 0.10.2, Debian's cyclonedds-tools) on formats/dds/cyclonedds-loopback.xml,
// `ddsperf -D 8 pub size 1k` against `ddsperf sub`, two processes, idle 2-core machine (issue 17).
constexpr double kDdsperfAnchor1KiB = 363e3;
// explica with one record per DDS sample, 1 KiB records, same machine and config (issue 17).
constexpr const char* kSingleRecordAnchor = "72-77 k records/s";
constexpr double kGoal1KiB = 200e3;

int main(int argc, char** argv) {
  std::uint64_t records = 300'000;
  std::vector<std::size_t> sizes{1024, 100};
  std::uint32_t domain = 1 + std::random_device{}() % 200;
  DdsStreamOptions defaults;
  std::uint32_t batch_bytes = defaults.batch_bytes;
  double batch_latency_ms = static_cast<double>(defaults.batch_latency.count()) / 1000.0;
  int ddsperf_seconds = 8;
  CLI::App app{
      "Throughput of a record stream over DDS between two processes on loopback (Cyclone config: "
      "$CYCLONEDDS_URI, default formats/dds/cyclonedds-loopback.xml) for each record size, beside ddsperf run on "
      "the same config (or its anchor figure when ddsperf is not installed). Two runs per size: raw payloads "
      "through DdsStreamWriter/Reader (the transport alone), and Problem records through DdsRecordSink/Source "
      "(plus encoding and decoding). Receiver figures run from its first record to the verified end marker; "
      "sender figures from the first write to close() returning (every record acknowledged).",
      "dds_bench"};
  app.add_option("--records", records, "records per run")
      ->check(explica::bench::at_least<std::uint64_t>(1))
      ->capture_default_str();
  app.add_option("--bytes", sizes, "record sizes in bytes, one run pair each (repeatable)")
      ->check(explica::bench::at_least<std::size_t>(0))
      ->capture_default_str();
  app.add_option("--batch-bytes", batch_bytes, "bytes per DDS sample (DdsStreamOptions::batch_bytes)")
      ->check(CLI::Range(1u, explica::dds::kMaxBatchBytes))
      ->capture_default_str();
  app.add_option("--batch-latency-ms", batch_latency_ms,
                 "longest wait of a record in an unsent batch, ms (0: one record per sample)")
      ->check(CLI::Range(0.0, 10'000.0))
      ->capture_default_str();
  app.add_option("--ddsperf-seconds", ddsperf_seconds, "seconds of each ddsperf publisher run (0: do not run it)")
      ->check(CLI::Range(0, 60))
      ->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id (default: random, 1-200; ddsperf uses the next one)")
      ->check(CLI::Range(0u, explica::dds::kMaxDomainId - 1));
  bool secure = false;
  app.add_flag("--secure", secure,
               "also run each size's raw stream and a latency run with DDS Security (scratch key folder)");
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  explica::dds::ensure_cyclone_config();
  Identities identities;
  std::filesystem::path keys;
  if (secure) {
    keys = std::filesystem::temp_directory_path() / ("explica-dds-bench-keys-" + std::to_string(getpid()));
    namespace sec = explica::security;
    sec::init_key_folder(keys, {{"bench_sender", sec::Role::Peer}, {"bench_receiver", sec::Role::Peer}}, {});
    identities.sender = sec::load_secure_identity(keys / "bench_sender", std::time(nullptr)).properties;
    identities.receiver = sec::load_secure_identity(keys / "bench_receiver", std::time(nullptr)).properties;
  }
  DdsStreamOptions options;
  options.domain_id = domain;
  options.batch_bytes = batch_bytes;
  options.batch_latency = std::chrono::microseconds(static_cast<std::int64_t>(batch_latency_ms * 1000));
  fmt::print("DDS record stream, two processes on loopback, {} records per run, domain {}, config {}\n", records,
             domain, std::getenv("CYCLONEDDS_URI"));
  fmt::print("batches of at most {} bytes, flushed after {} ms at the latest\n", batch_bytes, batch_latency_ms);
  const auto ddsperf = ddsperf_seconds > 0 ? find_on_path("ddsperf") : std::nullopt;
  bool ok = true;
  struct Row {
    std::size_t bytes;
    double raw, typed;
    std::optional<DdsperfResult> ddsperf;
    double secure_raw = 0;
    SideResult plain_sender, plain_receiver, secure_sender, secure_receiver;  // --secure: CPU per record
  };
  std::vector<Row> rows;
  for (const std::size_t bytes : sizes) {
    fmt::print("\n{}-byte records\n", bytes);
    Row row{bytes, 0, 0, std::nullopt};
    row.raw = run("raw payloads (DdsStreamWriter -> DdsStreamReader: reliable, volatile, KEEP_ALL, one instance)",
                  false, records, bytes, options, {}, Mode::Raw, &row.plain_receiver, &row.plain_sender);
    row.typed =
        run("Problem records (DdsRecordSink -> DdsRecordSource: + binary codec encode/decode)", true, records, bytes,
            options);
    ok = ok && row.raw > 0 && row.typed > 0;
    if (secure) {
      row.secure_raw = run("raw payloads with DDS Security (authenticated; data encrypted AES-GCM, submessages signed)",
                           false, records, bytes, options, identities, Mode::Raw, &row.secure_receiver,
                           &row.secure_sender);
      ok = ok && row.secure_raw > 0;
    }
    if (ddsperf) {
      // ddsperf's KS topic adds a 12-byte fixed part to its octet sequence: "size" is the whole sample.
      row.ddsperf = run_ddsperf(*ddsperf, bytes, ddsperf_seconds, domain + 1);
      if (row.ddsperf)
        fmt::print("ddsperf -D {} pub size {} / sub, domain {}: {} samples in {} s = {:.1f} k samples/s (best second "
                   "{:.1f} k)\n",
                   ddsperf_seconds, bytes, domain + 1, row.ddsperf->total, ddsperf_seconds,
                   row.ddsperf->samples_per_second / 1e3, row.ddsperf->peak_per_second / 1e3);
      else
        fmt::print("ddsperf -D {} pub size {}: did not run to completion (no samples counted)\n", ddsperf_seconds,
                   bytes);
    }
    rows.push_back(row);
  }
  fmt::print("\nsummary (receiver records/s; ddsperf samples/s, same config, same minute)\n");
  fmt::print("  {:>6}  {:>12}  {:>12}  {:>14}  {:>9}\n", "bytes", "raw", "Problem", "ddsperf", "raw/ddsperf");
  for (const Row& row : rows) {
    const std::string anchor = row.ddsperf ? fmt::format("{:.1f} k", row.ddsperf->samples_per_second / 1e3) : "-";
    const std::string ratio =
        row.ddsperf && row.raw > 0 ? fmt::format("{:.2f}", row.raw / row.ddsperf->samples_per_second) : "-";
    fmt::print("  {:>6}  {:>10.1f} k  {:>10.1f} k  {:>14}  {:>9}\n", row.bytes, row.raw / 1e3, row.typed / 1e3,
               anchor, ratio);
  }
  if (secure) {
    // On a loaded machine wall-clock rates swing from run to run; CPU per record (sender +
    // receiver process, discovery and handshake included) is the cost security adds.
    fmt::print("\nDDS Security (raw payloads): receiver records/s, and CPU us per record (sender + receiver)\n"
               "  {:>6}  {:>12}  {:>12}  {:>12}  {:>14}  {:>14}\n",
               "bytes", "plain", "secure", "secure/plain", "plain CPU", "secure CPU");
    const auto cpu_us = [](const SideResult& a, const SideResult& b) {
      return a.records > 0 ? (a.cpu_seconds + b.cpu_seconds) / static_cast<double>(a.records) * 1e6 : 0.0;
    };
    for (const Row& row : rows)
      fmt::print("  {:>6}  {:>10.1f} k  {:>10.1f} k  {:>12.2f}  {:>11.2f} us  {:>11.2f} us\n", row.bytes,
                 row.raw / 1e3, row.secure_raw / 1e3, row.raw > 0 ? row.secure_raw / row.raw : 0.0,
                 cpu_us(row.plain_sender, row.plain_receiver), cpu_us(row.secure_sender, row.secure_receiver));
    const std::uint64_t latency_records = 1000;
    fmt::print("\none-way latency, {}-byte records one at a time every {} ms, {} records\n", kLatencyBytes,
               kLatencyInterval.count(), latency_records);
    SideResult plain, protected_;
    run("plain", false, latency_records, kLatencyBytes, options, {}, Mode::Latency, &plain);
    run("DDS Security", false, latency_records, kLatencyBytes, options, identities, Mode::Latency, &protected_);
    ok = ok && plain.ok && protected_.ok;
    std::filesystem::remove_all(keys);
  }
  if (!ddsperf)
    fmt::print("ddsperf {}: not run; its anchor for 1 KiB samples is {:.0f} k samples/s (ddsperf of Cyclone 0.10.2, "
               "`-D 8 pub size 1k`, same loopback config, idle 2-core machine)\n",
               ddsperf_seconds > 0 ? "is not on PATH" : "--ddsperf-seconds 0", kDdsperfAnchor1KiB / 1e3);
  // The goal is absolute on an idle machine (200 k records/s where ddsperf does 363 k); on a
  // shared one only the ratio to ddsperf in the same minute carries over, so that is checked.
  const double goal_ratio = kGoal1KiB / kDdsperfAnchor1KiB;
  for (const Row& row : rows) {
    if (row.bytes != 1024 || row.raw <= 0) continue;
    if (row.ddsperf) {
      const double ratio = row.raw / row.ddsperf->samples_per_second;
      fmt::print("goal, 1 KiB: {:.0f} k records/s where ddsperf does {:.0f} k, i.e. >= {:.2f}x ddsperf; measured "
                 "{:.2f}x ({}), ~{:.0f} k records/s at ddsperf's idle-machine {:.0f} k; one record per sample was {}\n",
                 kGoal1KiB / 1e3, kDdsperfAnchor1KiB / 1e3, goal_ratio, ratio, ratio >= goal_ratio ? "met" : "not met",
                 ratio * kDdsperfAnchor1KiB / 1e3, kDdsperfAnchor1KiB / 1e3, kSingleRecordAnchor);
    } else {
      fmt::print("goal, 1 KiB: {:.0f} k records/s on an idle machine; measured {:.1f} k ({}; {:.2f}x the ddsperf "
                 "anchor); one record per sample was {}\n",
                 kGoal1KiB / 1e3, row.raw / 1e3, row.raw >= kGoal1KiB ? "met" : "not met",
                 row.raw / kDdsperfAnchor1KiB, kSingleRecordAnchor);
    }
  }
  return ok ? 0 : 1;
}
