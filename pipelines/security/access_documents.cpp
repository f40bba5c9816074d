// Governance and permissions XML (OMG DDS Security 1.1, section 9.4.1.2.3 and 9.4.1.3), the
// policy written in access_documents.hpp.
#include "pipelines/security/access_documents.hpp"

#include <fmt/core.h>

#include "pipelines/security/key_material.hpp"

namespace explica::security {

std::string_view role_name(Role role) {
  switch (role) {
    case Role::Coordinator: return "coordinator";
    case Role::Worker: return "worker";
    case Role::Peer: break;
  }
  return "peer";
}

Role role_from_name(std::string_view name) {
  if (name == "peer") return Role::Peer;
  if (name == "coordinator") return Role::Coordinator;
  if (name == "worker") return Role::Worker;
  throw SecurityError(fmt::format("role '{}' is not one of peer, coordinator, worker", name));
}

namespace {

// Every domain id explica accepts (dds_stream_options.hpp: kMaxDomainId).
constexpr const char* kDomains = "<domains><id_range><min>0</min><max>230</max></id_range></domains>";

// A rule's <publish> or <subscribe> part for the given topic patterns.  Explica uses no
// partitions; "*" also matches the default (empty) one.
std::string criteria(const char* kind, const std::vector<std::string>& topics) {
  std::string text = fmt::format("        <{}>\n          <topics>", kind);
  for (const auto& t : topics) text += fmt::format("<topic>{}</topic>", t);
  text += fmt::format("</topics>\n          <partitions><partition>*</partition></partitions>\n        </{}>\n", kind);
  return text;
}

std::string rule(const char* kind, const std::vector<std::string>& publish, const std::vector<std::string>& subscribe) {
  std::string text = fmt::format("      <{}>\n        {}\n", kind, kDomains);
  if (!publish.empty()) text += criteria("publish", publish);
  if (!subscribe.empty()) text += criteria("subscribe", subscribe);
  text += fmt::format("      </{}>\n", kind);
  return text;
}

}  // namespace

std::string governance_xml() {
  return fmt::format(R"(<?xml version="1.0" encoding="utf-8"?>
<!-- explica DDS Security governance (made by `explica dds keys`; signed copy: governance.p7s) -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="https://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      {}
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)",
                     kDomains);
}

std::string permissions_xml(const std::vector<Grant>& grants) {
  std::string text = R"(<?xml version="1.0" encoding="utf-8"?>
<!-- explica DDS Security permissions (made by `explica dds keys`; signed copy: permissions.p7s).
     Roles: coordinator = every topic; worker = every topic but publishing work (explica_work*);
     peer = every topic but the work and result topics (explica_work*, explica_result*). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="https://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
)";
  for (const auto& g : grants) {
    text += fmt::format("    <grant name=\"{}\">\n      <subject_name>{}</subject_name>\n", g.name, g.subject);
    // Cyclone reads these dates as UTC.
    text += fmt::format("      <validity><not_before>{}</not_before><not_after>{}</not_after></validity>\n",
                        iso_time(g.not_before), iso_time(g.not_after));
    switch (g.role) {
      case Role::Coordinator:
        break;
      case Role::Worker:
        // Cyclone 0.10 decides topic creation by the first rule naming the topic, whatever its
        // kind: the subscribe-only allow comes first so that a worker may create the work topic
        // (to read it); a publish still meets the deny.
        text += rule("allow_rule", {}, {kWorkTopics});
        text += rule("deny_rule", {kWorkTopics}, {});
        break;
      case Role::Peer:
        text += rule("deny_rule", {kWorkTopics, kResultTopics}, {kWorkTopics, kResultTopics});
        break;
    }
    text += rule("allow_rule", {"*"}, {"*"});
    text += "      <default>DENY</default>\n    </grant>\n";
  }
  text += "  </permissions>\n</dds>\n";
  return text;
}

}  // namespace explica::security
