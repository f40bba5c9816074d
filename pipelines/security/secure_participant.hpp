#pragma once
// What `--secure DIR` does: checks an identity folder (made by `explica dds keys`, layout in
// key_folder.hpp) and turns it into the participant QoS properties of Cyclone's DDS Security
// plugins (dds.sec.auth.*, dds.sec.access.*, dds.sec.crypto.*, and the CRL as
// org.eclipse.cyclonedds.sec.auth.crl).  QoS properties, not the <Security> element of
// CYCLONEDDS_URI: they take precedence over the XML, so a process's own config (or explica's
// loopback default) stays as it is and --secure alone decides.
//
// The check comes first because Cyclone's refusal is a bare "creating a participant failed"
// with the reason in its trace: here a missing, unreadable or damaged file, an identity
// certificate of the wrong CA, an expired or revoked one, a private key that is not the
// certificate's, documents not signed by the permissions CA and an identity without a grant
// each get a message naming the file.
#include <ctime>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace explica::security {

using Properties = std::vector<std::pair<std::string, std::string>>;

struct SecureIdentity {
  std::filesystem::path folder;  // absolute
  std::string subject;
  std::time_t expires = 0;
  Properties properties;
};

// Throws SecurityError (message names the file) unless `folder` is a usable identity folder at
// time `now`.
SecureIdentity load_secure_identity(const std::filesystem::path& folder, std::time_t now);

// `--secure DIR` of a command: loads and checks DIR, makes its properties the process's
// participant properties (every DDS participant from here on is secure) and prints one line
// to stderr naming the identity.  Call before any DDS endpoint opens.  `role`, when given
// ("worker", "coordinator"), is the part the command plays in a distributed run: an identity
// whose role may not play it (OU= of its subject; access_documents.hpp) is refused here with a
// message saying which identity to make, rather than by Cyclone at the first topic.
void use_secure_identity(const std::string& folder, const std::string& command, const std::string& role = "");

}  // namespace explica::security
