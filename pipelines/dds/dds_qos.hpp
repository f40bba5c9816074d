#pragma once
// The QoS of every DDS entity explica makes, in one place: Qos owns a dds_qos_t (dds_create_qos /
// dds_delete_qos) and set_reliable() gives it the only reliability/durability/history settings
// used, for the record streams' readers and writers (dds_topics.cpp) and the distributed runs'
// topics (pipelines/distributed/distributed_topics.cpp) alike, with the two blocking times below.
#include <dds/dds.h>

#include <cstdint>

namespace explica::dds {

class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

// How long dds_write may block on a reliable writer whose history is full:
//   kStreamMaxBlocking       record streams: the writer loop then checks for signals and vanished
//                            readers and tries again (dds_stream_writer.cpp), so it is short;
//   kDistributedMaxBlocking  a distributed run's small samples (peers, work, results, side inputs),
//                            written once each: a full history there is a stalled peer, and the
//                            write waits for it rather than failing the shard.
inline constexpr dds_duration_t kStreamMaxBlocking = DDS_MSECS(500);
inline constexpr dds_duration_t kDistributedMaxBlocking = DDS_SECS(10);

enum class Durability { Volatile, TransientLocal };

// Reliable, with `durability`; KEEP_ALL when keep_last is 0, else KEEP_LAST keep_last.
inline void set_reliable(const Qos& qos, Durability durability, std::int32_t keep_last, dds_duration_t max_blocking) {
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, max_blocking);
  dds_qset_durability(qos.get(),
                      durability == Durability::Volatile ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
  if (keep_last == 0)
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  else
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, keep_last);
}

}  // namespace explica::dds
