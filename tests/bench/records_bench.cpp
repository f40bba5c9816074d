// Record file throughput: write and read+verify 100,000 plan-like records of about 1 KB.
// Run: build/tests/bench/records_bench [--benchmark_repetitions=3]
// Prints records/s and MB/s (of uncompressed payload) for each, and the file size against the raw size.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"

namespace {

using namespace explica::formats;
namespace fs = std::filesystem;

constexpr int kRecords = 100000;

// About 1 KB each once encoded: a rover plan of 36-51 steps with its identifiers and statistics.
std::vector<Plan> make_plans() {
  std::mt19937_64 rng(42);
  std::vector<Plan> plans(kRecords);
  for (int i = 0; i < kRecords; ++i) {
    Plan& p = plans[static_cast<std::size_t>(i)];
    p.plan_id = "rover-4x4-h3-" + std::to_string(i) + "/ff";
    p.problem.problem_id = "rover-4x4-h3-" + std::to_string(i);
    p.problem.group_id = "rover-4x4-h3-" + std::to_string(i / 8);
    p.problem.domain_name = "rover";
    p.problem.public_goal = {"(stored l" + std::to_string(rng() % 16) + ")", "(observed l" + std::to_string(rng() % 16) + ")"};
    p.problem.hidden_goal = {"(visited l" + std::to_string(rng() % 16) + ")"};
    p.problem.seed = rng();
    p.planner = "ff";
    p.status = "solved";
    const int steps = 36 + static_cast<int>(rng() % 16);
    for (int k = 0; k < steps; ++k) {
      switch (rng() % 4) {
        case 0: p.actions.push_back("(load l" + std::to_string(rng() % 16) + ")"); break;
        case 1: p.actions.push_back("(unload l" + std::to_string(rng() % 16) + ")"); break;
        default: p.actions.push_back("(navigate l" + std::to_string(rng() % 16) + " l" + std::to_string(rng() % 16) + ")");
      }
    }
    p.cost = steps;
    p.statistics.expansions = rng() % 1000;
    p.statistics.evaluations = rng() % 5000;
  }
  return plans;
}

const std::vector<Plan>& plans() {
  static const std::vector<Plan> all = make_plans();
  return all;
}

std::uint64_t payload_bytes() {
  static const std::uint64_t total = [] {
    std::uint64_t n = 0;
    for (const auto& p : plans()) n += encode_record(p).size();
    return n;
  }();
  return total;
}

fs::path bench_file() { return fs::temp_directory_path() / ("explica-records-bench-" + std::to_string(::getpid()) + ".rec"); }

void BM_Write(benchmark::State& state) {
  const auto& all = plans();
  const fs::path path = bench_file();
  for (auto _ : state) {
    RecordFileSink<Plan> sink(path, "{}");
    for (const auto& p : all) sink.put(p);
    sink.close();
  }
  state.counters["records/s"] = benchmark::Counter(double(kRecords) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["MB/s"] = benchmark::Counter(double(payload_bytes()) * double(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
  state.counters["raw_MB"] = double(payload_bytes()) / 1e6;
  state.counters["file_MB"] = double(fs::file_size(path)) / 1e6;
  state.counters["file/raw"] = double(fs::file_size(path)) / double(payload_bytes());
  state.counters["avg_record_B"] = double(payload_bytes()) / kRecords;
}

void BM_ReadVerify(benchmark::State& state) {
  const fs::path path = bench_file();
  {
    RecordFileSink<Plan> sink(path, "{}");
    for (const auto& p : plans()) sink.put(p);
    sink.close();
  }
  std::uint64_t n = 0;
  for (auto _ : state) {
    RecordFileSource<Plan> source(path);
    Plan plan;
    while (source.next(plan)) ++n;
    benchmark::DoNotOptimize(plan);
  }
  if (n != std::uint64_t(kRecords) * state.iterations()) state.SkipWithError("record count mismatch");
  state.counters["records/s"] = benchmark::Counter(double(n), benchmark::Counter::kIsRate);
  state.counters["MB/s"] = benchmark::Counter(double(payload_bytes()) * double(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
  fs::remove(path);
}

BENCHMARK(BM_Write)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_ReadVerify)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
