#pragma once
// `explica worker`: a long-running process that joins the DDS domain, announces itself (name,
// host, pid, threads, explica version, schema fingerprint) on the peers topic with an automatic
// liveliness lease, and runs the shards coordinators address to it, one at a time, in the order
// they arrive.  Every shard runs in a private temporary folder: its inputs come over DDS, its
// output goes back over DDS (shard_files.hpp), nothing is assumed shared.
//
// It refuses work from a coordinator of another explica or schema version (handshake.hpp) and
// says so once per coordinator.  A coordinator that is lost (lease expired) takes its queued
// shards with it.  SIGINT/SIGTERM: the participant is deleted at once, so coordinators see the
// worker leave and hand its unfinished shards to others; the worker exits 0 without waiting for
// a running stage to end, and without waiting more than 2 s for DDS to let go (with its link
// down, Cyclone's teardown never returns).  Its scratch folder goes with it, even on SIGKILL
// (a reaper process removes it).
#include <chrono>
#include <cstdint>
#include <string>

#include "pipelines/distributed/distributed_topics.hpp"

namespace explica::distributed {

struct WorkerOptions {
  std::uint32_t domain_id = 0;
  unsigned threads = 0;  // threads of a record-wise shard's stage; 0 = one per core
  std::string name;      // default: HOST-PID
  std::chrono::milliseconds lease = kDefaultLease;
};

// Returns the exit code (0 after SIGINT/SIGTERM).
int run_worker(const WorkerOptions& options);

}  // namespace explica::distributed
