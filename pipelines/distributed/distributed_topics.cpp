// Topics, QoS and the participant of distributed runs (see distributed_topics.hpp).
#include "pipelines/distributed/distributed_topics.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <random>

#include "distributed_topics.h"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/dds/dds_topics.hpp"

namespace explica::distributed {

using dds::checked;

DistributedParticipant::DistributedParticipant(std::uint32_t domain_id, const Qos& participant_qos)
    : handle_(dds::create_participant_entity(domain_id, participant_qos.get(), {})) {}

DistributedParticipant::~DistributedParticipant() { close(); }

void DistributedParticipant::close() {
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

bool DistributedParticipant::close_within(std::chrono::milliseconds limit) {
  if (handle_ <= 0) return true;
  struct State {
    std::mutex mutex;
    std::condition_variable done_changed;
    bool done = false;
  };
  auto state = std::make_shared<State>();  // outlives this call when the deletion hangs
  const dds_entity_t handle = handle_;
  handle_ = 0;
  std::thread deleting([state, handle] {
    dds_delete(handle);
    const std::lock_guard lock(state->mutex);
    state->done = true;
    state->done_changed.notify_all();
  });
  std::unique_lock lock(state->mutex);
  if (state->done_changed.wait_for(lock, limit, [&] { return state->done; })) {
    lock.unlock();
    deleting.join();
    return true;
  }
  deleting.detach();
  return false;
}

std::unique_ptr<DistributedParticipant> create_participant(std::uint32_t domain_id, const Qos& participant_qos) {
  return std::make_unique<DistributedParticipant>(domain_id, participant_qos);
}

DistributedTopics create_topics(dds_entity_t pp) {
  DistributedTopics t;
  t.peers = checked(dds_create_topic(pp, &explica_distributed_Peer_desc, "explica_peers", nullptr, nullptr),
                    "creating topic explica_peers");
  t.work = checked(dds_create_topic(pp, &explica_distributed_WorkItem_desc, "explica_work", nullptr, nullptr),
                   "creating topic explica_work");
  t.results = checked(dds_create_topic(pp, &explica_distributed_ShardResult_desc, "explica_results", nullptr, nullptr),
                      "creating topic explica_results");
  t.side_requests = checked(
      dds_create_topic(pp, &explica_distributed_SideInputRequest_desc, "explica_side_requests", nullptr, nullptr),
      "creating topic explica_side_requests");
  t.side_inputs = checked(dds_create_topic(pp, &explica_distributed_SideInput_desc, "explica_side_inputs", nullptr, nullptr),
                          "creating topic explica_side_inputs");
  return t;
}

namespace {

// Peers, work and side inputs (distributed_topics.hpp says why each is so).
void durable(const Qos& q) { dds::set_reliable(q, dds::Durability::TransientLocal, 1, dds::kDistributedMaxBlocking); }
void results(const Qos& q) { dds::set_reliable(q, dds::Durability::Volatile, 0, dds::kDistributedMaxBlocking); }

}  // namespace

dds_entity_t create_peer_writer(dds_entity_t pp, dds_entity_t topic, std::chrono::milliseconds lease) {
  Qos q;
  durable(q);
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(lease.count()));
  return checked(dds_create_writer(pp, topic, q.get(), nullptr), "creating the peer writer");
}

dds_entity_t create_peer_reader(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  durable(q);
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);  // accepts any offered lease
  return checked(dds_create_reader(pp, topic, q.get(), nullptr), "creating the peer reader");
}

dds_entity_t create_work_writer(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  durable(q);
  return checked(dds_create_writer(pp, topic, q.get(), nullptr), "creating the work writer");
}

dds_entity_t create_work_reader(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  durable(q);
  return checked(dds_create_reader(pp, topic, q.get(), nullptr), "creating the work reader");
}

dds_entity_t create_result_writer(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  results(q);
  return checked(dds_create_writer(pp, topic, q.get(), nullptr), "creating the result writer");
}

dds_entity_t create_result_reader(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  results(q);
  return checked(dds_create_reader(pp, topic, q.get(), nullptr), "creating the result reader");
}

dds_entity_t create_side_writer(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  durable(q);
  return checked(dds_create_writer(pp, topic, q.get(), nullptr), "creating a side-input writer");
}

dds_entity_t create_side_reader(dds_entity_t pp, dds_entity_t topic) {
  Qos q;
  durable(q);
  return checked(dds_create_reader(pp, topic, q.get(), nullptr), "creating a side-input reader");
}

std::string PeerIdentity::describe(const std::string& role) const {
  return fmt::format("{} {} (host {}, pid {})", role, name, host, pid);
}

PeerIdentity this_process(const std::string& name) {
  PeerIdentity me;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown-host");
  me.host = host;
  me.pid = static_cast<long>(::getpid());
  me.name = name.empty() ? fmt::format("{}-{}", me.host, me.pid) : name;
  std::random_device rd;
  me.peer_id = fmt::format("{}/{}/{:08x}", me.host, me.pid, rd());
  return me;
}

}  // namespace explica::distributed
