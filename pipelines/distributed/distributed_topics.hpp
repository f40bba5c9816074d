#pragma once
// The DDS entities of a distributed run, made in one place so that coordinator and worker cannot
// drift apart on topic names or QoS (distributed_topics.idl says what each topic carries):
//
//   peers    reliable, transient-local, KEEP_LAST 1, automatic liveliness with lease `lease`
//            (offered by each process's writer; readers request none, so any lease matches)
//   work     reliable, transient-local, KEEP_LAST 1 per shard: a late-joining worker still sees
//            the shards handed to it, and a reassignment replaces the old sample
//   results  reliable, volatile, KEEP_ALL (the coordinator's reader exists before any work is
//            handed out, so nothing is published before it can be received)
//   side_requests, side_inputs   reliable, transient-local, KEEP_LAST 1 per instance: an answer
//            (or a request) written before its reader matched still arrives
//
// Every participant of a distributed run is created by create_participant(): the one place where
// DDS Security properties (--secure: dds::process_participant_properties()) join the
// participant QoS.
#include <dds/dds.h>

#include "pipelines/dds/dds_qos.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace explica::distributed {

// The participant QoS passed to create_participant() is a dds::Qos, so a caller (security) can
// add properties with dds_qset_prop(qos.get(), ...) before creating it.
using Qos = dds::Qos;

// Owns a participant; deleting it deletes every entity under it, so peers see this process
// leave at once (its peer instance is unregistered) rather than after a lease expiry.
class DistributedParticipant {
 public:
  DistributedParticipant(std::uint32_t domain_id, const Qos& participant_qos);
  ~DistributedParticipant();
  DistributedParticipant(const DistributedParticipant&) = delete;
  DistributedParticipant& operator=(const DistributedParticipant&) = delete;
  dds_entity_t handle() const { return handle_; }
  void close();  // deletes the participant now (idempotent)
  // close(), waiting at most `limit`; false when it did not return by then (it goes on in a
  // thread of its own, and the caller is expected to leave the process: _exit).  Deleting the
  // last participant tears Cyclone's domain down, which joins its receive threads after waking
  // them with a packet sent to its own address; with the interface down (a cut link) that packet
  // never arrives and the join never returns (issue 24, item 2).
  bool close_within(std::chrono::milliseconds limit);

 private:
  dds_entity_t handle_ = 0;
};

// The one function that creates a DDS participant for a distributed run (coordinator and
// worker): explica's Cyclone config unless CYCLONEDDS_URI is set, the domain id checked.
std::unique_ptr<DistributedParticipant> create_participant(std::uint32_t domain_id, const Qos& participant_qos);

inline constexpr std::chrono::milliseconds kDefaultLease{2000};

struct DistributedTopics {
  dds_entity_t peers = 0, work = 0, results = 0, side_requests = 0, side_inputs = 0;
};
DistributedTopics create_topics(dds_entity_t participant);

dds_entity_t create_peer_writer(dds_entity_t participant, dds_entity_t topic, std::chrono::milliseconds lease);
dds_entity_t create_peer_reader(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_work_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_work_reader(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_result_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_result_reader(dds_entity_t participant, dds_entity_t topic);
// Side-input requests and side inputs (one QoS for both topics and both ends).
dds_entity_t create_side_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_side_reader(dds_entity_t participant, dds_entity_t topic);

// This process as a peer: host name, pid, and a peer_id unique to this process.
struct PeerIdentity {
  std::string peer_id, host, name;
  long pid = 0;
  // "worker NAME (host H, pid P)" — how every message names a process.
  std::string describe(const std::string& role) const;
};
PeerIdentity this_process(const std::string& name);

}  // namespace explica::distributed
