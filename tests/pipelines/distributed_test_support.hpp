#pragma once
// Shared by the distributed_*_test.cpp files: child processes (explica workers and coordinators,
// optionally inside a network namespace), a small quickstart-like pipeline written by the test,
// and the content hashes of a run's manifest.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/child_process.hpp"

namespace explica::test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

inline bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

// A DDS domain id for this test process: derived from the pid, so two test binaries running at
// once (or a worker left by another user of the machine) do not meet.  offset: several per test.
inline std::string test_domain(int offset = 0) { return std::to_string(100 + (::getpid() * 7 + offset) % 120); }

using ChildProcess = test::ChildProcess;  // tests/child_process.hpp

// The quickstart at small scale: every record-wise stage kind the quickstart uses (generate,
// solve, label, featurize, score) and a whole-input one (train).  `train_count` sizes the step
// a test kills a worker in (train_plans: solve).
inline fs::path write_small_pipeline(const fs::path& dir, int train_count = 120) {
  const fs::path path = dir / "small.toml";
  std::ofstream out(path);
  out << "name = \"small\"\noutput_dir = \"out\"\n"
      << "[[steps]]\nid = \"train_problems\"\nstage = \"generate\"\n"
      << "parameters = { domain = \"rover\", count = " << train_count << ", seed = 1, min_hidden = 1, max_hidden = 3 }\n"
      << "[[steps]]\nid = \"train_plans\"\nstage = \"solve\"\ninputs = { problems = \"train_problems\" }\n"
      << "parameters = { search = \"ff\" }\n"
      << "[[steps]]\nid = \"train_labeled\"\nstage = \"label\"\ninputs = { plans = \"train_plans\" }\n"
      << "parameters = { labeler = \"rover-oracle\" }\n"
      << "[[steps]]\nid = \"train_features\"\nstage = \"featurize\"\ninputs = { plans = \"train_labeled\" }\n"
      << "parameters = { templates = \"ours\", label_scheme = \"pair\" }\n"
      << "[[steps]]\nid = \"model\"\nstage = \"train\"\ninputs = { sequences = \"train_features\" }\n"
      << "parameters = { c2 = 1.0, threads = 1 }\n"
      << "[[steps]]\nid = \"test_problems\"\nstage = \"generate\"\n"
      << "parameters = { domain = \"rover\", count = 20, seed = 2, min_hidden = 1, max_hidden = 6 }\n"
      << "[[steps]]\nid = \"test_plans\"\nstage = \"solve\"\ninputs = { problems = \"test_problems\" }\n"
      << "parameters = { search = \"ff\" }\n"
      << "[[steps]]\nid = \"test_labeled\"\nstage = \"label\"\ninputs = { plans = \"test_plans\" }\n"
      << "parameters = { labeler = \"rover-oracle\" }\n"
      << "[[steps]]\nid = \"scores\"\nstage = \"score\"\ninputs = { plans = \"test_labeled\", model = \"model\" }\n";
  return path;
}

// step id -> content_hash of a run's manifest.json.
inline std::map<std::string, std::string> content_hashes(const fs::path& out_dir) {
  std::ifstream in(out_dir / "manifest.json");
  std::map<std::string, std::string> hashes;
  if (!in) return hashes;
  const auto j = nlohmann::json::parse(in);
  for (const auto& [id, entry] : j.at("steps").items()) hashes[id] = entry.at("content_hash").get<std::string>();
  return hashes;
}

inline std::string loopback_config() {
  return std::string("file://") + EXPLICA_SOURCE_DIR + "/formats/dds/cyclonedds-loopback.xml";
}

}  // namespace explica::test
