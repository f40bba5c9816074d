// Throughput of a record stream over DDS between two processes on loopback (Cyclone config:
// $CYCLONEDDS_URI, default formats/dds/cyclonedds-loopback.xml), for 1 KiB and 100-byte
// records, printed beside ddsperf (Debian's cyclonedds-tools) run by this benchmark on the same
// config: `ddsperf -D 8 pub size S` against a `ddsperf sub` process on a random domain, its
// samples/s taken as the samples the subscriber counted over the publisher's 8 s.  Without
// ddsperf on PATH it prints the anchor measured with it (Cyclone 0.10.2, issue 17) instead.
//
//   build/tests/bench/dds_bench [--records N] [--bytes B]... [--batch-bytes B]
//                               [--batch-latency-ms MS] [--ddsperf-seconds S] [--domain D]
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
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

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
  std::uint64_t batches = 0;  // DDS samples the sender wrote (raw run only; 0 = not known)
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
double run(const char* title, bool typed, std::uint64_t records, std::size_t bytes, const DdsStreamOptions& base) {
  DdsStreamOptions options = base;
  options.topic = fmt::format("{}_{}", typed ? "bench_typed" : "bench_raw", bytes);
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
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  explica::dds::ensure_cyclone_config();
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
  };
  std::vector<Row> rows;
  for (const std::size_t bytes : sizes) {
    fmt::print("\n{}-byte records\n", bytes);
    Row row{bytes, 0, 0, std::nullopt};
    row.raw = run("raw payloads (DdsStreamWriter -> DdsStreamReader: reliable, volatile, KEEP_ALL, one instance)",
                  false, records, bytes, options);
    row.typed =
        run("Problem records (DdsRecordSink -> DdsRecordSource: + binary codec encode/decode)", true, records, bytes,
            options);
    ok = ok && row.raw > 0 && row.typed > 0;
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
