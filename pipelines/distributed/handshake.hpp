#pragma once
// The version/schema handshake of distributed runs.  A coordinator and a worker work together
// only when both run the same explica version and the same schema fingerprint: a hash over
// every record type's name, schema version and schema hash and every stage kind's name and
// version.  Anything else could make a worker's output bytes differ from a local run's, so a
// worker refuses work from another coordinator ("refusing work from coordinator ...") and the
// coordinator hands it none ("worker ... gets no work"), both saying which versions differ.
//
// For tests only: EXPLICA_DISTRIBUTED_FAKE_SCHEMA=TEXT makes this process announce TEXT as its
// schema fingerprint (a worker "of another schema version" without building another explica).
#include <string>

namespace explica::distributed {

struct BuildIdentity {
  std::string explica_version;
  std::string schema;
  bool operator==(const BuildIdentity&) const = default;
};

BuildIdentity this_build();

// Empty when compatible; else what differs, e.g. "explica 0.3.0, schema 1a2b... here; explica
// 0.2.0, schema 9f8e... there".
std::string incompatibility(const BuildIdentity& here, const BuildIdentity& there);

}  // namespace explica::distributed
