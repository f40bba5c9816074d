// The coordinator's view of the workers (see worker_liveness.hpp).
#include "pipelines/distributed/worker_liveness.hpp"

#include <fmt/core.h>

#include "distributed_topics.h"
#include "pipelines/dds/dds_error.hpp"

namespace explica::distributed {

std::string WorkerInfo::describe() const { return fmt::format("worker {} (host {}, pid {})", name, host, pid); }

const WorkerInfo* WorkerLiveness::find(const std::string& peer_id) const {
  const auto it = known_.find(peer_id);
  return it == known_.end() ? nullptr : &it->second;
}

std::vector<LivenessEvent> WorkerLiveness::update() {
  std::vector<LivenessEvent> events;
  void* samples[16] = {};
  dds_sample_info_t infos[16];
  for (;;) {
    samples[0] = nullptr;
    const dds_return_t n = dds::checked(dds_take(reader_, samples, infos, 16, 16), "taking peers");
    if (n == 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto& p = *static_cast<const explica_distributed_Peer*>(samples[i]);
      const std::string id = p.peer_id;  // the key: valid in invalid samples too
      if (infos[i].valid_data && infos[i].instance_state == DDS_IST_ALIVE) {
        if (std::string(p.role) != "worker") continue;
        if (p.leaving) {
          leaving_.insert(id);
          continue;
        }
        if (alive_.count(id)) continue;
        WorkerInfo w{id, p.name, p.host, p.pid, p.threads, {p.explica_version, p.schema}, false};
        const std::string why = incompatibility(build_, w.build);
        w.compatible = why.empty();
        known_[id] = w;
        if (w.compatible) {
          alive_[id] = w;
          events.push_back({LivenessEvent::Kind::Joined, w, ""});
        } else {
          events.push_back({LivenessEvent::Kind::Refused, w, why});
        }
      } else if (infos[i].instance_state != DDS_IST_ALIVE) {
        const auto it = alive_.find(id);
        if (it == alive_.end()) continue;
        // Cyclone ends a killed peer's instance disposed too, so only its own last word tells.
        events.push_back({leaving_.count(id) ? LivenessEvent::Kind::Left : LivenessEvent::Kind::Lost, it->second, ""});
        alive_.erase(it);
      }
    }
    dds_return_loan(reader_, samples, n);
  }
  return events;
}

}  // namespace explica::distributed
