// The coordinator of distributed runs (see distributed_executor.hpp).  One service thread owns
// every DDS call after start-up: it follows the workers (worker_liveness.hpp), hands out shards,
// takes results and prints progress; execute() registers a step, then writes the step's output
// from the results as they arrive, in input order.
#include "pipelines/distributed/distributed_executor.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <list>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "distributed_topics.h"
#include "formats/content_hash.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_writer.hpp"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/distributed/distributed_topics.hpp"
#include "pipelines/distributed/handshake.hpp"
#include "pipelines/distributed/worker_liveness.hpp"
#include "pipelines/sharding/shard_files.hpp"
#include "pipelines/sharding/shard_plan.hpp"

namespace explica::distributed {

using dds::checked;
using namespace sharding;
using Clock = std::chrono::steady_clock;

namespace {

struct InputData {
  std::string role, header;
  std::uint32_t record_count = 0;
  std::shared_ptr<const std::string> records, file;  // whole inputs shared by every shard
  std::string file_hash;  // a side input of a record-wise step: sent by hash (`file` stays unsent)
};

struct Result {
  std::string header, records, file;
  std::uint64_t record_count = 0;
};

struct Shard {
  std::uint64_t index = 0;
  std::string work_id, parameters;
  std::vector<InputData> inputs;
  std::uint64_t input_records = 0;
  std::string assigned;  // worker peer_id; empty: waiting for one
  bool done = false;
  std::optional<Result> result;  // until execute() wrote it
};

struct ActiveStep {
  std::string step_id, stage, header_parameters;
  std::string parameters, prefix;  // the stage parameters as JSON; "<coordinator>/<n>/<run>/<step>"
  std::vector<InputData> whole_inputs;
  bool whole = false;
  std::vector<Shard> shards;  // a record-wise step's grow while execute() reads its input
  std::size_t shard_count = 0;  // all of them, known before the first is cut
  std::size_t done = 0;
  std::uint64_t records_done = 0;
  std::string error;
  Clock::time_point started = Clock::now(), last_progress = Clock::now();
};

dds_sequence_octet octets(const std::string* s) {
  dds_sequence_octet o{};
  if (!s) return o;
  o._length = o._maximum = static_cast<std::uint32_t>(s->size());
  o._buffer = reinterpret_cast<std::uint8_t*>(const_cast<char*>(s->data()));
  return o;
}

char* text(const std::string& s) { return const_cast<char*>(s.c_str()); }

std::string bytes_of(const dds_sequence_octet& s) {
  return std::string(reinterpret_cast<const char*>(s._buffer), s._length);
}

}  // namespace

struct DistributedStepExecutor::Impl {
  DistributedOptions options;
  PeerIdentity me = this_process("coordinator");
  BuildIdentity build = this_build();
  Qos participant_qos;
  std::unique_ptr<DistributedParticipant> participant;
  DistributedTopics topics;
  dds_entity_t peer_writer = 0, peer_reader = 0, work_writer = 0, result_reader = 0, waitset = 0;
  dds_entity_t side_request_reader = 0, side_input_writer = 0;
  dds_entity_t step_added = 0;  // guard condition: execute() registered a step (hand it out now)
  std::unique_ptr<WorkerLiveness> liveness;

  std::mutex mutex;
  std::condition_variable changed;
  std::list<ActiveStep*> steps;
  std::map<std::string, unsigned> in_flight;  // worker peer_id -> shards handed to it, not done
  std::optional<Clock::time_point> no_worker_since;
  std::size_t alive = 0;
  bool stopping = false;
  std::thread service;
  std::uint64_t step_counter = 0;
  std::atomic<bool> started_any{false};
  // Side inputs by content hash: the bytes (kept for the coordinator's life: a worker may join
  // or restart in a later step), whether they were published, and what answering cost.
  std::map<std::string, std::shared_ptr<const std::string>> side_inputs;
  std::set<std::string> side_published;
  std::uint64_t side_sent = 0, side_bytes_sent = 0, side_requests = 0;

  explicit Impl(DistributedOptions o) : options(o) {
    participant = create_participant(options.domain_id, participant_qos);
    const dds_entity_t pp = participant->handle();
    topics = create_topics(pp);
    peer_writer = create_peer_writer(pp, topics.peers, options.lease);
    peer_reader = create_peer_reader(pp, topics.peers);
    work_writer = create_work_writer(pp, topics.work);
    result_reader = create_result_reader(pp, topics.results);
    side_request_reader = create_side_reader(pp, topics.side_requests);
    side_input_writer = create_side_writer(pp, topics.side_inputs);
    liveness = std::make_unique<WorkerLiveness>(peer_reader, build);
    // Wake-ups: peers announced, lost (liveliness changed) or matched, results arrived, workers
    // matched on the work topic.
    checked(dds_set_status_mask(peer_reader, DDS_LIVELINESS_CHANGED_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS),
            "setting the peer status mask");
    checked(dds_set_status_mask(work_writer, DDS_PUBLICATION_MATCHED_STATUS), "setting the work status mask");
    waitset = checked(dds_create_waitset(pp), "creating a waitset");
    checked(dds_waitset_attach(waitset, peer_reader, 0), "attaching to a waitset");
    checked(dds_waitset_attach(waitset, work_writer, 0), "attaching to a waitset");
    checked(dds_waitset_attach(
                waitset, checked(dds_create_readcondition(peer_reader, DDS_ANY_STATE), "a read condition"), 0),
            "attaching to a waitset");
    checked(dds_waitset_attach(
                waitset, checked(dds_create_readcondition(result_reader, DDS_ANY_STATE), "a read condition"), 0),
            "attaching to a waitset");
    checked(dds_waitset_attach(
                waitset, checked(dds_create_readcondition(side_request_reader, DDS_ANY_STATE), "a read condition"), 0),
            "attaching to a waitset");
    // Without it a new step's first shards waited for the wait's timeout (up to 50 ms per step).
    step_added = checked(dds_create_guardcondition(pp), "creating a guard condition");
    checked(dds_waitset_attach(waitset, step_added, 0), "attaching to a waitset");
    explica_distributed_Peer announce{};
    announce.peer_id = text(me.peer_id);
    announce.role = const_cast<char*>("coordinator");
    announce.name = text(me.name);
    announce.host = text(me.host);
    announce.pid = static_cast<std::int32_t>(me.pid);
    announce.explica_version = text(build.explica_version);
    announce.schema = text(build.schema);
    checked(dds_write(peer_writer, &announce), "announcing the coordinator");
    fmt::print(stderr, "distributed: coordinator (host {}, pid {}) on DDS domain {} ({}, schema {})\n", me.host, me.pid,
               options.domain_id, build.explica_version, build.schema);
    service = std::thread([this] { serve(); });
  }

  ~Impl() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    dds_set_guardcondition(step_added, true);
    service.join();
    participant->close();
  }

  void serve() {
    while (true) {
      {
        std::unique_lock lock(mutex);
        if (stopping) return;
        dds_set_guardcondition(step_added, false);
        try {
          follow_workers();
          take_results();
          answer_side_requests();
          hand_out();
          check_no_workers();
          print_progress();
        } catch (const std::exception& e) {
          for (auto* s : steps)
            if (s->error.empty()) s->error = std::string("distributed run: ") + e.what();
        }
      }
      changed.notify_all();
      dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(50));
    }
  }

  void follow_workers() {
    // The statuses that woke the waitset are reset here: one left set triggers the waitset at
    // once on every wait, and the service thread spun on it, taking a core from the workers
    // (3.3 CPU s of the coordinator against 1.75 of its one worker, 300 problems).  What they
    // announce is read below from the peers themselves.
    std::uint32_t status = 0;
    dds_take_status(peer_reader, &status, DDS_LIVELINESS_CHANGED_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS);
    dds_take_status(work_writer, &status, DDS_PUBLICATION_MATCHED_STATUS);
    for (const auto& e : liveness->update()) {
      switch (e.kind) {
        case LivenessEvent::Kind::Joined:
          fmt::print(stderr, "distributed: {} joined ({})\n", e.worker.describe(),
                     e.worker.threads ? fmt::format("{} thread(s)", e.worker.threads) : std::string("one thread per core"));
          break;
        case LivenessEvent::Kind::Refused:
          fmt::print(stderr,
                     "distributed: {} runs another explica or schema version ({}): it gets no work; start workers of "
                     "this build\n",
                     e.worker.describe(), e.detail);
          break;
        case LivenessEvent::Kind::Lost:
        case LivenessEvent::Kind::Left: {
          std::vector<std::string> given_back;
          for (auto* s : steps)
            for (auto& shard : s->shards)
              if (!shard.done && shard.assigned == e.worker.peer_id) {
                shard.assigned.clear();
                given_back.push_back(fmt::format("{} shard {}", s->step_id, shard.index));
              }
          in_flight.erase(e.worker.peer_id);
          std::string list;
          for (const auto& g : given_back) list += (list.empty() ? "" : ", ") + g;
          fmt::print(stderr, "distributed: {} {}; {} unfinished shard(s) go to other workers{}{}\n", e.worker.describe(),
                     e.kind == LivenessEvent::Kind::Left
                         ? "left (SIGINT/SIGTERM)"
                         : "lost: its liveliness lease expired (killed, host down or link cut)",
                     given_back.size(), list.empty() ? "" : ": ", list);
          break;
        }
      }
    }
    alive = liveness->alive().size();
  }

  Shard* find_shard(const std::string& work_id, ActiveStep** step) {
    for (auto* s : steps)
      for (auto& shard : s->shards)
        if (shard.work_id == work_id) {
          *step = s;
          return &shard;
        }
    return nullptr;
  }

  void retire(const Shard& shard) {
    // Disposing the instance frees it from the writer's transient-local history: a worker that
    // joins later does not see shards that are done.
    explica_distributed_WorkItem key{};
    key.work_id = text(shard.work_id);
    static const std::string empty;
    key.coordinator = key.worker = key.explica_version = key.schema = key.step = key.stage = key.parameters =
        key.header_parameters = text(empty);
    dds_dispose(work_writer, &key);
  }

  void take_results() {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = checked(dds_take(result_reader, samples, infos, 8, 8), "taking results");
      if (n == 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto& r = *static_cast<const explica_distributed_ShardResult*>(samples[i]);
        ActiveStep* step = nullptr;
        Shard* shard = find_shard(r.work_id, &step);
        const WorkerInfo* from = liveness->find(r.worker);
        const std::string who = from ? from->describe() : std::string("worker ") + r.worker;
        if (!shard) continue;  // a step that finished (or another coordinator's)
        if (shard->done) {
          fmt::print(stderr, "distributed: dropped a late result of {} shard {} from {} (already taken)\n",
                     step->step_id, shard->index, who);
          continue;
        }
        if (r.error[0] != '\0') {
          if (step->error.empty()) step->error = r.error;
          continue;
        }
        // Whoever sent it (the worker it is assigned to, or one thought lost): it frees the slot of
        // the worker the shard is assigned to now.
        if (!shard->assigned.empty() && in_flight[shard->assigned] > 0) --in_flight[shard->assigned];
        shard->done = true;
        shard->result = Result{r.header, bytes_of(r.records), bytes_of(r.file), r.record_count};
        shard->inputs.clear();
        ++step->done;
        step->records_done += shard->input_records ? shard->input_records : r.record_count;
        retire(*shard);
      }
      dds_return_loan(result_reader, samples, n);
    }
  }

  // A worker lacking a side input asks for it by hash; the bytes go out once (transient-local:
  // workers that join later get them from the writer's history), again only when a worker asks
  // again after waiting (attempt > 0).  A hash this coordinator does not hold is not answered.
  void answer_side_requests() {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = checked(dds_take(side_request_reader, samples, infos, 8, 8), "taking side-input requests");
      if (n == 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE) continue;
        const auto& r = *static_cast<const explica_distributed_SideInputRequest*>(samples[i]);
        if (me.peer_id != r.coordinator) continue;
        ++side_requests;
        const auto it = side_inputs.find(r.file_hash);
        if (it == side_inputs.end()) continue;
        if (side_published.count(it->first) && r.attempt == 0) continue;
        explica_distributed_SideInput side{};
        side.file_hash = text(it->first);
        side.coordinator = text(me.peer_id);
        side.file = octets(it->second.get());
        checked(dds_write(side_input_writer, &side), "sending a side input");
        side_published.insert(it->first);
        ++side_sent;
        side_bytes_sent += it->second->size();
      }
      dds_return_loan(side_request_reader, samples, n);
    }
  }

  void hand_out() {
    for (auto* s : steps) {
      if (!s->error.empty()) continue;
      for (auto& shard : s->shards) {
        if (shard.done || !shard.assigned.empty()) continue;
        const WorkerInfo* best = nullptr;
        for (const auto& [id, w] : liveness->alive())
          if (in_flight[id] < kInFlightPerWorker && (!best || in_flight[id] < in_flight[best->peer_id])) best = &w;
        if (!best) return;
        publish(*s, shard, best->peer_id);
        shard.assigned = best->peer_id;
        ++in_flight[best->peer_id];
      }
    }
  }

  void publish(const ActiveStep& s, const Shard& shard, const std::string& worker) {
    std::vector<explica_distributed_ShardInput> inputs(shard.inputs.size());
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const auto& in = shard.inputs[i];
      inputs[i].role = text(in.role);
      inputs[i].header = text(in.header);
      inputs[i].record_count = in.record_count;
      inputs[i].records = octets(in.records.get());
      inputs[i].file = in.file_hash.empty() ? octets(in.file.get()) : dds_sequence_octet{};
      inputs[i].file_hash = text(in.file_hash);
    }
    explica_distributed_WorkItem w{};
    w.work_id = text(shard.work_id);
    w.coordinator = text(me.peer_id);
    w.worker = text(worker);
    w.explica_version = text(build.explica_version);
    w.schema = text(build.schema);
    w.step = text(s.step_id);
    w.stage = text(s.stage);
    w.parameters = text(shard.parameters);
    w.header_parameters = text(s.header_parameters);
    w.whole = s.whole;
    w.shard = shard.index;
    w.shard_count = s.shard_count;
    w.inputs._length = w.inputs._maximum = static_cast<std::uint32_t>(inputs.size());
    w.inputs._buffer = inputs.data();
    checked(dds_write(work_writer, &w), "handing out a shard");
  }

  bool work_left() const {
    for (const auto* s : steps)
      if (s->error.empty() && s->done < s->shard_count) return true;
    return false;
  }

  void check_no_workers() {
    if (alive > 0 || !work_left()) {
      no_worker_since.reset();
      return;
    }
    if (!no_worker_since) no_worker_since = Clock::now();
    const double waited = std::chrono::duration<double>(Clock::now() - *no_worker_since).count();
    if (waited < options.wait_seconds) return;
    for (auto* s : steps)
      if (s->error.empty())
        s->error = fmt::format(
            "step {}: no worker alive for {:.0f} s (--wait) with {} of {} shard(s) left; the steps that finished are "
            "kept, rerun to resume (start `explica worker --domain {}`)",
            s->step_id, options.wait_seconds, s->shard_count - s->done, s->shard_count, options.domain_id);
  }

  void print_progress() {
    const auto now = Clock::now();
    for (auto* s : steps) {
      if (now - s->last_progress < std::chrono::seconds(2)) continue;
      s->last_progress = now;
      const double seconds = std::chrono::duration<double>(now - s->started).count();
      fmt::print(stderr, "[{}] distributed: {}/{} shards done, {} worker(s) alive, {:.1f} records/s\n", s->step_id,
                 s->done, s->shard_count, alive, seconds > 0 ? double(s->records_done) / seconds : 0.0);
    }
  }

  void wait_for_workers(unsigned wanted) {
    std::unique_lock lock(mutex);
    const auto deadline = Clock::now() + std::chrono::duration<double>(options.wait_seconds);
    auto last = Clock::now();
    while (alive < wanted) {
      if (Clock::now() >= deadline)
        throw DistributedRunError(fmt::format(
            "distributed: {} of {} worker(s) (--min-workers) joined DDS domain {} within {:.0f} s (--wait); start "
            "`explica worker --domain {}` on the machines (same explica build, same CYCLONEDDS_URI)",
            alive, wanted, options.domain_id, options.wait_seconds, options.domain_id));
      if (Clock::now() - last > std::chrono::seconds(2)) {
        last = Clock::now();
        fmt::print(stderr, "distributed: waiting for {} worker(s), {} alive\n", wanted, alive);
      }
      changed.wait_for(lock, std::chrono::milliseconds(200));
    }
  }

  // The step with its whole inputs read and, unless its records are cut into shards, every shard.
  ActiveStep build_step(const pipelines::StageKind& kind, const pipelines::StageRun& run,
                        const pipelines::StepExecution& exec, const ShardPlan& plan) {
    ActiveStep s;
    s.step_id = exec.step_id;
    s.stage = kind.name;
    s.header_parameters = run.header_parameters;
    s.whole = plan.placement == StepPlacement::WholeInput;
    s.parameters = run.parameters.values().dump();
    s.prefix = fmt::format("{}/{}/{}/{}", me.peer_id, step_counter++, exec.run_id, exec.step_id);
    // Whole inputs (every input of a whole-input step, side inputs of a record-wise one).
    for (const auto& [role, endpoint] : run.inputs) {
      if (role == plan.sharded_role && !s.whole) continue;
      InputData in;
      in.role = role;
      in.file = std::make_shared<const std::string>(read_file_bytes(endpoint.location));
      if (!s.whole) in.file_hash = formats::content_hash_hex(*in.file);
      s.whole_inputs.push_back(std::move(in));
    }
    if (s.whole) {
      add_shard(s, s.parameters).inputs = s.whole_inputs;
    } else if (plan.sharded_role.empty()) {  // generate: shards of problems by index
      for (auto& range : cut_step(kind, run, plan, shard_records()))
        add_shard(s, range.parameters.dump()).inputs = s.whole_inputs;
    } else {
      const std::uint64_t n =
          formats::RecordFileReader::read_header_and_footer(run.input(plan.sharded_role).location).second.record_count;
      s.shard_count = std::max<std::uint64_t>(1, (n + shard_records() - 1) / shard_records());
      return s;
    }
    s.shard_count = s.shards.size();
    return s;
  }

  std::uint64_t shard_records() const { return std::max<std::uint64_t>(1, options.shard_size); }

  static Shard& add_shard(ActiveStep& s, std::string shard_parameters) {
    Shard& shard = s.shards.emplace_back();
    shard.index = s.shards.size() - 1;
    shard.work_id = fmt::format("{}/{}", s.prefix, shard.index);
    shard.parameters = std::move(shard_parameters);
    return shard;
  }

  // Cuts the sharded input of a registered record-wise step into shards as it reads it, each one
  // handed out as soon as it is cut: the worker starts on the first shard while the rest of the
  // input is read (reading 2,000 problems took 25-38 ms, 2-3 % of a one-worker solve step, during
  // which the worker waited).
  void cut_records(ActiveStep& s, const pipelines::StageRun& run, const ShardPlan& plan) {
    formats::RecordFileReader reader(run.input(plan.sharded_role).location);
    const std::string header = header_to_json(reader.header());
    const std::uint64_t R = shard_records();
    std::string_view payload;
    auto records = std::make_shared<std::string>();
    std::uint32_t in_shard = 0;
    std::size_t cut = 0;
    auto close_shard = [&] {
      {
        std::lock_guard lock(mutex);
        Shard& shard = add_shard(s, s.parameters);
        shard.inputs = s.whole_inputs;
        InputData in;
        in.role = plan.sharded_role;
        in.header = header;
        in.record_count = in_shard;
        in.records = records;
        shard.inputs.push_back(std::move(in));
        shard.input_records = in_shard;
      }
      dds_set_guardcondition(step_added, true);
      records = std::make_shared<std::string>();
      in_shard = 0;
      ++cut;
    };
    while (reader.next(payload)) {
      append_frame(*records, payload);
      if (++in_shard == R) close_shard();
    }
    if (in_shard > 0 || cut == 0) close_shard();
    if (cut != s.shard_count)
      throw std::runtime_error(fmt::format("step {}: {} holds {} shard(s) of records, its footer said {}", s.step_id,
                                           run.input(plan.sharded_role).location, cut, s.shard_count));
  }

  void execute(const pipelines::StageKind& kind, pipelines::StageRun& run, const pipelines::StepExecution& exec) {
    const ShardPlan plan = plan_step(kind, run);
    if (plan.placement == StepPlacement::Coordinator) {
      fmt::print(stderr, "[{}] distributed: runs in the coordinator (a *_file parameter names a file workers cannot "
                         "read)\n", exec.step_id);
      kind.run(run);
      return;
    }
    // --min-workers holds back the first step only; later, losing workers is what --wait is for.
    if (!started_any.exchange(true)) wait_for_workers(options.min_workers);
    ActiveStep step = build_step(kind, run, exec, plan);
    fmt::print(stderr, "[{}] distributed: {} shard(s){}\n", exec.step_id, step.shard_count,
               step.whole ? " (whole-input stage: one worker)" : fmt::format(" of up to {} records", options.shard_size));
    {
      std::lock_guard lock(mutex);
      for (const auto& in : step.whole_inputs)
        if (!in.file_hash.empty()) side_inputs.emplace(in.file_hash, in.file);
      steps.push_back(&step);
    }
    dds_set_guardcondition(step_added, true);
    struct Unregister {
      Impl& impl;
      ActiveStep* step;
      ~Unregister() {
        std::lock_guard lock(impl.mutex);
        impl.steps.remove(step);
        for (auto& shard : step->shards)
          if (!shard.done && !shard.assigned.empty() && impl.in_flight[shard.assigned] > 0) {
            --impl.in_flight[shard.assigned];
            impl.retire(shard);
          }
      }
    } unregister{*this, &step};
    if (step.shards.size() < step.shard_count) cut_records(step, run, plan);

    std::optional<formats::RecordFileWriter> writer;
    std::size_t next = 0;
    std::unique_lock lock(mutex);
    while (next < step.shards.size()) {
      if (!step.error.empty()) throw DistributedRunError(step.error);
      Shard& shard = step.shards[next];
      if (!shard.result) {
        changed.wait_for(lock, std::chrono::milliseconds(200));
        continue;
      }
      Result result = std::move(*shard.result);
      shard.result.reset();
      ++next;
      lock.unlock();
      if (step.whole) {
        formats::replace_file(run.output.location, result.file);
      } else {
        if (!writer) writer.emplace(run.output.location, header_from_json(result.header));
        for_each_frame(result.records, [&](std::string_view p) { writer->append(p); });
      }
      lock.lock();
    }
    lock.unlock();
    if (writer) writer->commit();
    const double seconds = std::chrono::duration<double>(Clock::now() - step.started).count();
    fmt::print(stderr, "[{}] distributed: {}/{} shards done, {} worker(s) alive, {:.1f} records/s\n", step.step_id,
               step.done, step.shards.size(), alive, seconds > 0 ? double(step.records_done) / seconds : 0.0);
    std::lock_guard relock(mutex);
    if (side_requests > 0)
      fmt::print(stderr, "[{}] distributed: side inputs sent {} time(s) ({} bytes) on {} request(s) so far\n",
                 step.step_id, side_sent, side_bytes_sent, side_requests);
  }
};

DistributedStepExecutor::DistributedStepExecutor(DistributedOptions options)
    : impl_(std::make_unique<Impl>(options)) {}

DistributedStepExecutor::~DistributedStepExecutor() = default;

nlohmann::json DistributedStepExecutor::execute(const pipelines::StageKind& kind, pipelines::StageRun& run,
                                      const pipelines::StepExecution& step) {
  impl_->execute(kind, run, step);
  return nullptr;
}

}  // namespace explica::distributed
