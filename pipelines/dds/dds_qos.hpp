#pragma once
// Owns a dds_qos_t (dds_create_qos / dds_delete_qos), for every place that builds a QoS: the
// record streams' topics, readers and writers (dds_topics.cpp) and the distributed runs'
// participants and topics (pipelines/distributed/), where security adds properties with
// dds_qset_prop(qos.get(), ...) before the participant is created.
#include <dds/dds.h>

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

}  // namespace explica::dds
