// The worker loop (see worker_loop.hpp).
#include "pipelines/distributed/worker_loop.hpp"

#include <fmt/core.h>
#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <list>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <stop_token>
#include <thread>

#include "distributed_topics.h"
#include "formats/content_hash.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/output_files.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/termination_signals.hpp"
#include "pipelines/distributed/handshake.hpp"
#include "pipelines/sharding/shard_files.hpp"

namespace explica::distributed {
namespace {

namespace fs = std::filesystem;
using dds::checked;
using namespace sharding;

struct Input {
  std::string role, header, records, file;
  std::string file_hash;  // a side input: `path` is this worker's copy (SideInputs)
  fs::path path;
};

struct Job {
  std::string work_id, coordinator, step, stage, parameters, header_parameters;
  bool whole = false;
  std::uint64_t shard = 0, shard_count = 0;
  std::vector<Input> inputs;
  // Made by prepare() on the loop's thread before the shard is ready to run:
  const pipelines::StageKind* kind = nullptr;
  std::shared_ptr<pipelines::StageRun> run;
  std::vector<fs::path> made;  // its files in the shard folder (inputs written, the output)
  std::string error;           // why it failed (before, or while, its stage ran)
};

struct Outcome {
  std::string error, header, records, file;
  std::uint64_t record_count = 0;
};

std::string bytes_of(const dds_sequence_octet& s) {
  return std::string(reinterpret_cast<const char*>(s._buffer), s._length);
}

dds_sequence_octet octets(const std::string& s) {
  dds_sequence_octet o{};
  o._length = o._maximum = static_cast<std::uint32_t>(s.size());
  o._buffer = reinterpret_cast<std::uint8_t*>(const_cast<char*>(s.data()));
  o._release = false;
  return o;
}

Job job_from(const explica_distributed_WorkItem& w) {
  Job j{w.work_id, w.coordinator, w.step, w.stage, w.parameters, w.header_parameters, w.whole, w.shard, w.shard_count, {}};
  for (std::uint32_t i = 0; i < w.inputs._length; ++i) {
    const auto& in = w.inputs._buffer[i];
    j.inputs.push_back({in.role, in.header, bytes_of(in.records), bytes_of(in.file), in.file_hash, {}});
  }
  return j;
}

// A shard's files live in one folder for every shard under names of their own ("N-ROLE.rec",
// "N-output.rec") and are unlinked by name after it: making and removing a folder per shard cost
// a directory walk each time, and the next shard's inputs are written (on the loop's thread)
// while the one before runs.  prepare() writes the inputs and makes the stage run; every failure
// becomes the job's error.
void prepare(Job& job, const fs::path& folder, std::uint64_t n, unsigned threads) {
  try {
    const pipelines::StageKind* kind = pipelines::find_stage_kind(job.stage);
    if (!kind) throw std::runtime_error("this worker has no stage kind '" + job.stage + "'");
    fs::create_directories(folder);
    const fs::path output = folder / fmt::format("{}-output.rec", n);
    job.made.push_back(output);
    auto run = std::make_shared<pipelines::StageRun>(
        pipelines::StageRun{{}, pipelines::Endpoint{pipelines::Endpoint::Kind::File, output.string()},
                            pipelines::StageParameters(kind->name, {}), job.header_parameters});
    for (auto& in : job.inputs) {
      if (in.file_hash.empty()) {  // a side input's `path` is this worker's copy (read, never written, here)
        in.path = folder / fmt::format("{}-{}.rec", n, in.role);
        job.made.push_back(in.path);
        if (!in.file.empty()) formats::replace_file(in.path, in.file);
        else write_record_file(in.path, header_from_json(in.header), in.records);
        in.file = std::string();
        in.records = std::string();
      }
      run->inputs[in.role] = pipelines::Endpoint{pipelines::Endpoint::Kind::File, in.path.string()};
    }
    nlohmann::json parameters = nlohmann::json::parse(job.parameters);
    if (!job.whole)
      for (const auto& spec : kind->parameters)
        if (spec.name == "threads") parameters["threads"] = threads;
    run->parameters = pipelines::StageParameters(kind->name, parameters, kind->parameters);
    job.kind = kind;
    job.run = std::move(run);
  } catch (const std::exception& e) {
    job.error = e.what();
  }
}

// Runs a prepared shard's stage (on the stage thread).
void run_stage(Job& job) {
  if (!job.error.empty()) return;
  try {
    job.kind->run(*job.run);
  } catch (const std::exception& e) {
    job.error = e.what();
  }
}

// The outcome of a shard that ran, from its output file (on the loop's thread); its files go.
Outcome collect(const Job& job) {
  Outcome out;
  out.error = job.error;
  if (out.error.empty()) try {
      const fs::path output = job.run->output.location;
      if (job.whole) {
        out.file = read_file_bytes(output);
        out.record_count = formats::RecordFileReader::read_header_and_footer(output).second.record_count;
      } else {
        formats::RecordFileReader reader(output);
        out.header = header_to_json(reader.header());
        std::string_view payload;
        while (reader.next(payload)) append_frame(out.records, payload);
        out.record_count = reader.records_read();
      }
    } catch (const std::exception& e) {
      out.error = e.what();
    }
  for (const auto& path : job.made) {
    std::error_code ignored;
    fs::remove(path, ignored);
  }
  return out;
}

// Removes `folder` when this process ends, however it ends (SIGKILL included; issue 24, item
// 6c: a killed worker's scratch folder in /dev/shm used to stay until another worker started on
// that host).  A child process, forked while this one has no other thread yet (before the DDS
// participant exists), ignores the termination signals a terminal sends the whole group, waits
// for the end of a pipe whose writing end only this process holds, then removes the folder and
// exits.  Decision: a reaper rather than an unlinked folder or memfd, because the stages read
// and write their files by path (record files are written beside their name and renamed).  The
// sweep of dead workers' folders at start stays, for a reaper that was killed too.
void start_scratch_reaper(const fs::path& folder) {
  int ends[2];
  if (::pipe2(ends, O_CLOEXEC) != 0) return;  // best effort: the next worker's sweep remains
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(ends[0]);
    ::close(ends[1]);
    return;
  }
  if (pid == 0) {
    ::close(ends[1]);
    for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::signal(s, SIG_IGN);
    if (const int null = ::open("/dev/null", O_RDWR); null >= 0) {
      ::dup2(null, STDIN_FILENO);
      ::dup2(null, STDOUT_FILENO);  // a caller reading the worker's output sees its end at once
      ::close(null);
    }
    char byte = 0;
    while (::read(ends[0], &byte, 1) < 0 && errno == EINTR) {
    }
    std::error_code ignored;
    fs::remove_all(folder, ignored);
    ::_exit(0);
  }
  ::close(ends[0]);  // the writing end stays open, unused, until this process ends
}

// The side inputs this worker holds (distributed_topics.idl): files in its scratch folder named
// by their content hash, kept across shards, steps and coordinators, so that a worker receives a
// model once, and the stage adapters' cache by file hash (load_model_input) loads it once.  At
// most kCapacity files (least recently used out, never one a queued or running shard names):
// decision: a handful of models is what a pipeline's record-wise steps use; more would only fill
// /dev/shm.
class SideInputs {
 public:
  static constexpr std::size_t kCapacity = 8;
  explicit SideInputs(fs::path folder) : folder_(std::move(folder)) {}

  const fs::path* find(const std::string& hash) {
    const auto it = std::find_if(held_.begin(), held_.end(), [&](const auto& h) { return h.first == hash; });
    if (it == held_.end()) return nullptr;
    held_.splice(held_.begin(), held_, it);  // most recent first
    return &held_.front().second;
  }

  // Keeps `bytes` when they are what `hash` says and not held yet; false when they are not.
  bool keep(const std::string& hash, std::string_view bytes, const std::set<std::string>& in_use) {
    if (formats::content_hash_hex(bytes) != hash) return false;
    if (find(hash)) return true;
    std::error_code made;
    fs::create_directories(folder_, made);
    const fs::path path = folder_ / (hash + ".rec");
    formats::replace_file(path, bytes);
    held_.emplace_front(hash, path);
    for (auto it = std::prev(held_.end()); held_.size() > kCapacity && it != held_.begin();) {
      auto victim = it--;
      if (in_use.count(victim->first)) continue;
      std::error_code ignored;
      fs::remove(victim->second, ignored);
      held_.erase(victim);
    }
    return true;
  }

 private:
  fs::path folder_;
  std::list<std::pair<std::string, fs::path>> held_;
};

// How long a worker waits for a side input it asked for before asking again (the coordinator
// then sends it again).  A request and its answer take a few ms on loopback; decision: 2 s, so
// that a lost answer costs a shard two seconds, not the run.
constexpr std::chrono::milliseconds kSideInputRetry{2000};

// How long leaving may spend deleting the participant (normally a few ms; Cyclone lingers at
// most its WriterLingerDuration, 1 s, for unacknowledged data).  Well inside the shutdown
// deadline of termination_signals.hpp, so the worker ends by its own choice, with exit 0.
constexpr std::chrono::milliseconds kParticipantCloseLimit{2000};

struct PeerInfo {
  std::string role, name, host;
  long pid = 0;
  BuildIdentity build;
  std::string describe() const { return fmt::format("{} {} (host {}, pid {})", role, name, host, pid); }
};

}  // namespace

int run_worker(const WorkerOptions& options) {
  dds::TerminationSignalScope signals;
  // Every shard opens record files, and each reader and writer allocates zstd tables of a few
  // hundred KB: above glibc's mmap threshold, so each came as fresh pages from the kernel and
  // went back at the shard's end (page faults and zeroing: a good part of the 1.6 ms of worker
  // CPU a shard cost beside its records, 300 rover problems in shards of 1 vs of 300).  Kept in
  // the heap instead, they are reused shard after shard; the worker's peak memory is a shard's.
  ::mallopt(M_MMAP_THRESHOLD, 64 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 256 << 20);
  const PeerIdentity me = this_process(options.name);
  const BuildIdentity build = this_build();
  const std::string who = me.describe("worker");
  std::random_device rd;
  // Shard files live in memory when they can (/dev/shm, unless TMPDIR says where): the record
  // file writer fsyncs every file, which on a busy disk cost more than a small shard's work.
  const char* tmpdir = std::getenv("TMPDIR");
  std::error_code shm_error;
  const fs::path base = (!tmpdir || !*tmpdir) && fs::is_directory("/dev/shm", shm_error) && ::access("/dev/shm", W_OK) == 0
                            ? fs::path("/dev/shm")
                            : fs::temp_directory_path();
  const fs::path scratch = base / fmt::format("explica-worker-{}-{:08x}", me.pid, rd());
  // Made now, so that it exists (and is cleaned) for the worker's whole life.
  std::error_code made;
  fs::create_directories(scratch, made);
  start_scratch_reaper(scratch);
  // Folders of workers that died with their reaper (both killed) go when the next one starts here.
  std::error_code sweep_error;
  for (const auto& entry : fs::directory_iterator(base, sweep_error)) {
    const std::string name = entry.path().filename().string();
    long pid = 0;
    if (std::sscanf(name.c_str(), "explica-worker-%ld-", &pid) != 1 || pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    fs::remove_all(entry.path(), ignored);
  }
  Qos participant_qos;
  auto participant = create_participant(options.domain_id, participant_qos);
  const dds_entity_t pp = participant->handle();
  const DistributedTopics topics = create_topics(pp);
  const dds_entity_t peer_writer = create_peer_writer(pp, topics.peers, options.lease);
  const dds_entity_t peer_reader = create_peer_reader(pp, topics.peers);
  const dds_entity_t work_reader = create_work_reader(pp, topics.work);
  const dds_entity_t result_writer = create_result_writer(pp, topics.results);
  const dds_entity_t side_request_writer = create_side_writer(pp, topics.side_requests);
  const dds_entity_t side_input_reader = create_side_reader(pp, topics.side_inputs);
  const dds_entity_t waitset = checked(dds_create_waitset(pp), "creating a waitset");
  checked(dds_waitset_attach(waitset, checked(dds_create_readcondition(peer_reader, DDS_ANY_STATE), "a read condition"), 0),
          "attaching to a waitset");
  checked(dds_waitset_attach(waitset, checked(dds_create_readcondition(work_reader, DDS_ANY_STATE), "a read condition"), 0),
          "attaching to a waitset");
  checked(dds_waitset_attach(waitset, checked(dds_create_readcondition(side_input_reader, DDS_ANY_STATE), "a read condition"), 0),
          "attaching to a waitset");
  // The stage thread wakes the loop the moment a shard is done (its result leaves at once).
  const dds_entity_t shard_done = checked(dds_create_guardcondition(pp), "creating a guard condition");
  checked(dds_waitset_attach(waitset, shard_done, 0), "attaching to a waitset");

  explica_distributed_Peer announce{};
  announce.peer_id = const_cast<char*>(me.peer_id.c_str());
  announce.role = const_cast<char*>("worker");
  announce.name = const_cast<char*>(me.name.c_str());
  announce.host = const_cast<char*>(me.host.c_str());
  announce.pid = static_cast<std::int32_t>(me.pid);
  announce.threads = options.threads;
  announce.explica_version = const_cast<char*>(build.explica_version.c_str());
  announce.schema = const_cast<char*>(build.schema.c_str());
  checked(dds_write(peer_writer, &announce), "announcing the worker");
  fmt::print(stderr, "explica {}: joined DDS domain {} ({}, schema {}, {}, lease {} ms); waiting for work\n", who,
             options.domain_id, build.explica_version, build.schema,
             options.threads ? fmt::format("{} thread(s)", options.threads) : std::string("threads: one per core"),
             options.lease.count());

  std::map<std::string, PeerInfo> coordinators;  // peer_id -> who
  std::set<std::string> refused;                  // coordinators told once
  std::deque<Job> queue;  // shards received whose side inputs this worker does not hold yet
  // Shared with the stage thread (stage_mutex): the shards ready to run (side inputs held), in
  // the order they arrived, the one running, and those run whose results are not published yet.
  struct Done {
    Job job;
    double seconds = 0;
  };
  std::mutex stage_mutex;
  std::condition_variable_any stage_wanted;
  std::deque<Job> ready;
  std::deque<Done> finished;
  Job current;  // written by the stage thread under the mutex only
  bool busy = false, leaving = false;
  SideInputs side_inputs(scratch / "side-inputs");
  struct Asked {
    std::string coordinator;
    std::uint32_t attempt = 0;
    std::chrono::steady_clock::time_point at;
  };
  std::map<std::string, Asked> asked;  // side inputs asked for and not received, by hash
  const auto in_use = [&] {
    std::set<std::string> hashes;
    const std::lock_guard lock(stage_mutex);
    for (const auto* jobs : {&queue, &ready})
      for (const auto& j : *jobs)
        for (const auto& in : j.inputs) hashes.insert(in.file_hash);
    if (busy)
      for (const auto& in : current.inputs) hashes.insert(in.file_hash);
    return hashes;
  };
  // Drops the shards `gone` says, whether waiting for a side input or ready (their files go);
  // how many.
  const auto drop = [&](const auto& gone) {
    std::vector<Job> dropped;
    {
      const std::lock_guard lock(stage_mutex);
      for (auto* jobs : {&queue, &ready})
        for (auto it = jobs->begin(); it != jobs->end();)
          if (gone(*it)) {
            dropped.push_back(std::move(*it));
            it = jobs->erase(it);
          } else {
            ++it;
          }
    }
    for (const auto& job : dropped)
      for (const auto& path : job.made) {
        std::error_code ignored;
        fs::remove(path, ignored);
      }
    return dropped.size();
  };
  const auto ask = [&](const std::string& hash, const std::string& coordinator, std::uint32_t attempt) {
    explica_distributed_SideInputRequest r{};
    r.worker = const_cast<char*>(me.peer_id.c_str());
    r.file_hash = const_cast<char*>(hash.c_str());
    r.coordinator = const_cast<char*>(coordinator.c_str());
    r.attempt = attempt;
    checked(dds_write(side_request_writer, &r), "asking for a side input");
    asked[hash] = Asked{coordinator, attempt, std::chrono::steady_clock::now()};
  };

  // One stage thread for the worker's life (a thread made per shard cost a clone, a stack and
  // its page faults each time).  It runs stages only: the loop below writes a shard's inputs
  // before it is ready and, once it is done, reads its output and publishes the result, on
  // another core while the next shard runs; the stage thread takes the next ready shard itself.
  // When the loop handed each shard to the stage thread and published its result first, and the
  // stage thread wrote the inputs and read the output, a shard's end and the next one's start
  // waited for the loop to wake from its waitset, for dds_write (0.4-0.6 ms for a 5.6 KB result
  // on loopback) and for the shard's files (0.5 ms): about 1.7 ms per shard, 10 % of a 1.3 s
  // solve step of 80 shards with one worker.  Destroyed first on any way out of this function:
  // a jthread asks it to stop and joins it.
  const fs::path shard_folder = scratch / "shard";
  std::uint64_t prepared = 0;  // shards prepared: their files' numbers
  std::jthread stage_thread([&](std::stop_token stop) {
    for (;;) {
      {
        std::unique_lock lock(stage_mutex);
        busy = false;
        if (!stage_wanted.wait(lock, stop, [&] { return !ready.empty() && !leaving; })) return;
        current = std::move(ready.front());
        ready.pop_front();
        busy = true;
      }
      const auto started = std::chrono::steady_clock::now();
      run_stage(current);
      {
        const std::lock_guard lock(stage_mutex);
        finished.push_back(
            {std::move(current), std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()});
      }
      dds_set_guardcondition(shard_done, true);
    }
  });
  const auto publish_finished = [&] {
    dds_set_guardcondition(shard_done, false);
    std::deque<Done> results;
    {
      const std::lock_guard lock(stage_mutex);
      results.swap(finished);
    }
    for (const Done& d : results) {
      const Outcome outcome = collect(d.job);
      explica_distributed_ShardResult r{};
      r.work_id = const_cast<char*>(d.job.work_id.c_str());
      r.worker = const_cast<char*>(me.peer_id.c_str());
      const std::string error = outcome.error.empty()
                                    ? ""
                                    : fmt::format("{}: step {} shard {}: {}", who, d.job.step, d.job.shard, outcome.error);
      r.error = const_cast<char*>(error.c_str());
      r.record_count = outcome.record_count;
      r.header = const_cast<char*>(outcome.header.c_str());
      r.records = octets(outcome.records);
      r.file = octets(outcome.file);
      checked(dds_write(result_writer, &r), "publishing a shard's result");
      if (!error.empty()) fmt::print(stderr, "explica {}\n", error);
      else
        fmt::print(stderr, "explica {}: step {} shard {}/{} done ({} records out, {:.4f} s)\n", who, d.job.step,
                   d.job.shard + 1, d.job.shard_count, outcome.record_count, d.seconds);
    }
  };

  const auto finish = [&](int signal_number) {
    // Hand back: deleting the participant unregisters this worker at once.
    std::size_t unfinished = 0;
    {
      const std::lock_guard lock(stage_mutex);
      leaving = true;  // the stage thread starts no other shard
      // Results not yet published go back too: publishing may block with the link down.
      unfinished = queue.size() + ready.size() + (busy ? 1 : 0) + finished.size();
      ready.clear();
    }
    fmt::print(stderr, "explica {}: {}, leaving; {} unfinished shard(s) go back to the coordinator\n", who,
               signal_number == SIGINT ? "SIGINT" : "SIGTERM", unfinished);
    announce.leaving = true;
    dds_write(peer_writer, &announce);
    dds_wait_for_acks(peer_writer, DDS_MSECS(500));
    // Bounded: with the link down Cyclone's teardown never returns (close_within); what the
    // coordinator needs was said above or will be learnt from the lease, and nothing else is
    // left to do but remove the scratch folder.
    if (!participant->close_within(kParticipantCloseLimit)) {
      fmt::print(stderr,
                 "explica {}: DDS did not let go of the network within {} ms (a cut link?); leaving without it\n",
                 who, kParticipantCloseLimit.count());
      std::error_code ignored;
      fs::remove_all(scratch, ignored);
      std::fflush(stderr);
      ::_exit(0);
    }
    if (const std::lock_guard lock(stage_mutex); busy) {
      // The stage cannot be interrupted; it only writes into the scratch folder, removed here.
      std::error_code ignored;
      fs::remove_all(scratch, ignored);
      std::fflush(stderr);
      ::_exit(0);
    }
    std::error_code ignored;
    fs::remove_all(scratch, ignored);
    return 0;
  };

  void* samples[16] = {};
  dds_sample_info_t infos[16];
  for (;;) {
    if (const int s = dds::termination_signal(); s != 0) return finish(s);

    // Coordinators: who they are, whether they are compatible, whether they are gone.
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = checked(dds_take(peer_reader, samples, infos, 16, 16), "taking peers");
      if (n == 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        const auto& p = *static_cast<const explica_distributed_Peer*>(samples[i]);
        const std::string id = p.peer_id;
        if (infos[i].valid_data && infos[i].instance_state == DDS_IST_ALIVE) {
          if (std::string(p.role) != "coordinator" || coordinators.count(id)) continue;
          PeerInfo info{p.role, p.name, p.host, p.pid, {p.explica_version, p.schema}};
          const std::string why = incompatibility(build, info.build);
          if (!why.empty()) {
            fmt::print(stderr,
                       "explica {}: refusing work from {}: it runs another explica or schema version ({}); start a "
                       "worker of the coordinator's build\n",
                       who, info.describe(), why);
            refused.insert(id);
          } else {
            fmt::print(stderr, "explica {}: found {}\n", who, info.describe());
          }
          coordinators[id] = info;
        } else if (infos[i].instance_state != DDS_IST_ALIVE) {
          const auto it = coordinators.find(id);
          if (it == coordinators.end()) continue;
          const auto dropped = drop([&](const Job& j) { return j.coordinator == id; });
          fmt::print(stderr, "explica {}: {} {}; dropped its {} queued shard(s)\n", who, it->second.describe(),
                     infos[i].instance_state == DDS_IST_NOT_ALIVE_DISPOSED ? "finished" : "is gone (lease expired)",
                     dropped);
          coordinators.erase(it);
        }
      }
      dds_return_loan(peer_reader, samples, n);
    }

    // Work addressed to this worker; a sample for another worker means the shard was reassigned.
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = checked(dds_take(work_reader, samples, infos, 16, 16), "taking work");
      if (n == 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        const auto& w = *static_cast<const explica_distributed_WorkItem*>(samples[i]);
        const std::string work_id = w.work_id;
        if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE || std::string(w.worker) != me.peer_id) {
          drop([&](const Job& j) { return j.work_id == work_id; });
          continue;
        }
        const std::string why = incompatibility(build, BuildIdentity{w.explica_version, w.schema});
        if (!why.empty()) {
          if (refused.insert(w.coordinator).second)
            fmt::print(stderr, "explica {}: refusing work from coordinator {}: another explica or schema version ({})\n",
                       who, w.coordinator, why);
          continue;
        }
        // A shard seen again (rediscovery after a cut link, or handed back to this worker) runs
        // again: outputs are deterministic and the coordinator takes a shard's result once.
        bool known = false;
        {
          const std::lock_guard lock(stage_mutex);
          known = busy && current.work_id == work_id;
          for (const auto* jobs : {&queue, &ready})
            for (const auto& j : *jobs) known = known || j.work_id == work_id;
        }
        if (!known) queue.push_back(job_from(w));
      }
      dds_return_loan(work_reader, samples, n);
    }

    // Side inputs: kept when they are what their hash says (any coordinator's: this worker is
    // likely to need them), and the request that asked for them withdrawn.
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = checked(dds_take(side_input_reader, samples, infos, 16, 16), "taking side inputs");
      if (n == 0) break;
      const std::set<std::string> used = in_use();
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto& side = *static_cast<const explica_distributed_SideInput*>(samples[i]);
        const std::string hash = side.file_hash;
        const std::string_view bytes(reinterpret_cast<const char*>(side.file._buffer), side.file._length);
        if (!side_inputs.keep(hash, bytes, used)) {
          fmt::print(stderr, "explica {}: dropped side input {}: its bytes do not have that hash\n", who, hash);
          continue;
        }
        if (const auto it = asked.find(hash); it != asked.end()) {
          explica_distributed_SideInputRequest key{};
          key.worker = const_cast<char*>(me.peer_id.c_str());
          key.file_hash = const_cast<char*>(hash.c_str());
          key.coordinator = const_cast<char*>(it->second.coordinator.c_str());
          dds_dispose(side_request_writer, &key);
          asked.erase(it);
          fmt::print(stderr, "explica {}: received side input {} ({} bytes), kept for later shards\n", who, hash,
                     bytes.size());
        }
      }
      dds_return_loan(side_input_reader, samples, n);
    }

    publish_finished();
    // Shards go to the stage thread in the order they arrived, with their input files written,
    // once this worker holds their side inputs.  Those it lacks it asks for as soon as a shard naming them arrives (again after
    // kSideInputRetry without an answer), so the answer is on its way while earlier shards run.
    for (const auto& job : queue)
      for (const auto& in : job.inputs) {
        if (in.file_hash.empty() || side_inputs.find(in.file_hash)) continue;
        const auto it = asked.find(in.file_hash);
        if (it == asked.end()) ask(in.file_hash, job.coordinator, 0);
        else if (std::chrono::steady_clock::now() - it->second.at >= kSideInputRetry)
          ask(in.file_hash, job.coordinator, it->second.attempt + 1);
      }
    while (!queue.empty()) {
      Job& next = queue.front();
      const bool held = std::all_of(next.inputs.begin(), next.inputs.end(), [&](Input& in) {
        if (in.file_hash.empty()) return true;
        const fs::path* path = side_inputs.find(in.file_hash);
        if (path) in.path = *path;
        return path != nullptr;
      });
      if (!held) break;
      prepare(next, shard_folder, prepared++, options.threads);
      {
        const std::lock_guard lock(stage_mutex);
        ready.push_back(std::move(next));
        queue.pop_front();
      }
      stage_wanted.notify_one();  // at once: the stage thread need not wait for the next one's files
    }
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
  }
}

}  // namespace explica::distributed
