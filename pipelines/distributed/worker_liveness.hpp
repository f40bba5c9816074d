#pragma once
// The coordinator's view of the workers, from the peers topic: who joined (and whether its build
// is compatible: handshake.hpp), who is alive, and who was lost.  Built on DDS liveliness: each
// worker's peer writer offers an automatic liveliness lease (default 2 s, `explica worker
// --lease`); when the process dies, its host goes away or its link is cut, the lease expires and
// its peer instance turns not alive; a worker that leaves on SIGINT/SIGTERM first announces
// leaving=true, then deletes its participant, and its instance turns not alive at once.  Every message names the
// process: worker NAME (host H, pid P).
#include <dds/dds.h>

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "pipelines/distributed/handshake.hpp"

namespace explica::distributed {

struct WorkerInfo {
  std::string peer_id, name, host;
  long pid = 0;
  unsigned threads = 0;
  BuildIdentity build;
  bool compatible = false;
  std::string describe() const;  // "worker NAME (host H, pid P)"
};

struct LivenessEvent {
  enum class Kind { Joined, Refused, Lost, Left } kind;
  WorkerInfo worker;
  std::string detail;  // Refused: what differs
};

class WorkerLiveness {
 public:
  WorkerLiveness(dds_entity_t peer_reader, BuildIdentity build) : reader_(peer_reader), build_(std::move(build)) {}
  // Takes every peer sample that arrived; returns what changed.
  std::vector<LivenessEvent> update();
  // Compatible workers alive now, by peer_id.
  const std::map<std::string, WorkerInfo>& alive() const { return alive_; }
  const WorkerInfo* find(const std::string& peer_id) const;  // alive, refused or lost

 private:
  dds_entity_t reader_;
  BuildIdentity build_;
  std::map<std::string, WorkerInfo> alive_;
  std::set<std::string> leaving_;            // announced leaving=true (SIGINT/SIGTERM)
  std::map<std::string, WorkerInfo> known_;  // every worker ever seen (messages about late results)
};

}  // namespace explica::distributed
