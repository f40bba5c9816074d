#pragma once
// A key folder: everything the DDS Security of a group of explica processes needs, made and
// changed only by `explica dds keys init|add|revoke`.
//
//   DIR/ca/identity_ca.key, permissions_ca.key   the CAs' private keys: stay with whoever runs
//                                                `dds keys`; never copied to a host
//   DIR/ca/identities.json                       every identity made: name, role, serial,
//                                                validity, revoked or not
//   DIR/identity_ca.pem, permissions_ca.pem      the CAs' certificates (self-signed, 10 years)
//   DIR/governance.xml|.p7s, permissions.xml|.p7s  the access documents and their S/MIME copies
//   DIR/crl.pem                                  the identity CA's revocation list
//   DIR/NAME/                                    one folder per identity, what `--secure DIR/NAME`
//                                                reads (copy it to that host): identity.pem,
//                                                identity.key (mode 0600), and copies of the
//                                                public files above; cyclonedds-security.xml, the
//                                                same settings as a Cyclone config for Cyclone's
//                                                own tools (ddsperf), with absolute paths
//
// Expiry: an identity certificate is valid for --days (default 365) or until --expires; the
// permissions grant has the same validity.  Cyclone's authentication plugin refuses an expired
// certificate, its own (no participant) and a remote one (no handshake).
// Revocation (`dds keys revoke`): the identity's serial goes on the CRL, which every host's
// Cyclone checks (org.eclipse.cyclonedds.sec.auth.crl, supported by 0.10.2's plugin), and its
// grant leaves the permissions document.  The CRL is what refuses a revoked identity that kept
// an old copy of its folder (an old permissions.p7s still names it and is still validly
// signed), so after a revocation the new crl.pem must reach every other host.
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pipelines/security/access_documents.hpp"

namespace explica::security {

struct IdentitySpec {
  std::string name;
  Role role = Role::Peer;
};
// "NAME" or "NAME:ROLE".  Without a role: "coordinator" is the coordinator, "worker" and
// names starting with "worker" are workers, anything else a peer.  NAME: 1..64 of
// [A-Za-z0-9._-], starting with a letter or digit, not "ca".  Throws SecurityError.
IdentitySpec parse_identity_spec(const std::string& text);

struct IdentityTerms {
  int days = 365;                        // validity from now
  std::optional<std::time_t> expires;    // instead of days: this exact end (may be past: tests)
};

// Makes DIR (which must not exist or be empty) with both CAs, one identity per spec, the
// documents and the CRL.  Returns the identity folders made.
std::vector<std::filesystem::path> init_key_folder(const std::filesystem::path& dir,
                                                   const std::vector<IdentitySpec>& identities,
                                                   const IdentityTerms& terms);
// Adds one identity to an existing key folder (its name must be new) and re-signs the
// permissions document into every identity folder.  Returns its folder.
std::filesystem::path add_identity(const std::filesystem::path& dir, const IdentitySpec& identity,
                                   const IdentityTerms& terms);
// Revokes an identity: CRL entry, grant removed, documents re-signed into every folder.
void revoke_identity(const std::filesystem::path& dir, const std::string& name);

// Reads the text of a key folder's registry (ca/identities.json) as `dds keys add|revoke` read
// it, with exact JSON types (formats/json_fields.hpp: a serial of 1.5 is damage, not serial 1);
// returns how many identities it lists.  Throws SecurityError naming `path` and the field.
std::size_t check_key_registry(std::string_view text, const std::filesystem::path& path);

// The files an identity folder holds.
namespace files {
inline constexpr const char* kIdentityCa = "identity_ca.pem";
inline constexpr const char* kPermissionsCa = "permissions_ca.pem";
inline constexpr const char* kGovernance = "governance.p7s";
inline constexpr const char* kPermissions = "permissions.p7s";
inline constexpr const char* kCrl = "crl.pem";
inline constexpr const char* kCertificate = "identity.pem";
inline constexpr const char* kPrivateKey = "identity.key";
inline constexpr const char* kCycloneConfig = "cyclonedds-security.xml";
}  // namespace files

}  // namespace explica::security
