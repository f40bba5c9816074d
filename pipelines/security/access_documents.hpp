#pragma once
// The two DDS Security access-control documents of a key folder, as XML text (signed later by
// the permissions CA, key_material.hpp):
//
// Governance (one for all): on every domain explica uses (0..230) no unauthenticated
// participant is let in, joining is access-controlled, discovery and liveliness are encrypted,
// and every topic's data is encrypted (AES-GCM: encrypt-then-MAC, so also signed) with its
// submessages signed, and reading and writing are access-controlled.
//
// Permissions (one grant per identity, bound by subject name), by role:
//   coordinator  publish and subscribe every topic: it hands out work and collects results.
//   worker       every topic except publishing work: it reads work and inputs and writes
//                results (and record streams), but cannot hand out work.
//   peer         every topic except the work and result topics: the processes of
//                `explica stage` and `explica dds send|receive`, which take no part in a
//                distributed run's work protocol.
// A revoked identity has no grant (and is on the CRL).  The work and result topics are the
// ones whose names match kWorkTopics and kResultTopics; distributed runs must name their
// topics so.
#include <ctime>
#include <string>
#include <string_view>
#include <vector>

namespace explica::security {

enum class Role { Peer, Coordinator, Worker };
std::string_view role_name(Role role);
// "peer", "coordinator", "worker"; throws SecurityError otherwise.
Role role_from_name(std::string_view name);

// DDS topic-name patterns (fnmatch, as the permissions document wants them).
inline constexpr const char* kWorkTopics = "explica_work*";
inline constexpr const char* kResultTopics = "explica_result*";

struct Grant {
  std::string name;     // the identity (host or role) name
  std::string subject;  // its certificate's subject, "CN=name,OU=role,O=explica"
  Role role = Role::Peer;
  std::time_t not_before = 0;
  std::time_t not_after = 0;
};

std::string governance_xml();
std::string permissions_xml(const std::vector<Grant>& grants);

}  // namespace explica::security
