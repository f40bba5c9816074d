// `explica dds keys init|add|revoke`: making and changing a key folder (layout and policy in
// key_folder.hpp).  Key material is random, so two runs never make the same bytes; everything
// else (documents, folder layout) follows from the identities listed in ca/identities.json.
#include "pipelines/security/key_folder.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "formats/json_fields.hpp"
#include "formats/output_files.hpp"
#include "pipelines/security/key_material.hpp"

namespace explica::security {
namespace fs = std::filesystem;

namespace {

constexpr const char* kOrganization = "explica";
constexpr std::time_t kDay = 24 * 3600;
// CAs (and so the CRL, whose next update is the identity CA's end) last ten years.
constexpr std::time_t kCaLifetime = 3650 * kDay;
// Certificates start an hour in the past, so a host whose clock is a little behind accepts them.
constexpr std::time_t kClockSkew = 3600;

std::time_t now() { return std::chrono::system_clock::to_time_t(std::chrono::system_clock::now()); }

// Writes `text` to `path` by rename (formats::replace_file), with `mode` from the start
// (private keys: 0600).
void write_file(const fs::path& path, const std::string& text, mode_t mode) {
  try {
    formats::replace_file(path, text, mode);
  } catch (const formats::OutputFileError& e) {
    throw SecurityError(e.what());
  }
}
void write_public(const fs::path& path, const std::string& text) { write_file(path, text, 0644); }
void write_secret(const fs::path& path, const std::string& text) { write_file(path, text, 0600); }

std::string subject_for(const IdentitySpec& spec) {
  return fmt::format("CN={},OU={},O={}", spec.name, role_name(spec.role), kOrganization);
}

struct Entry {
  std::string name;
  Role role = Role::Peer;
  std::uint64_t serial = 0;
  std::time_t not_before = 0, not_after = 0;
  bool revoked = false;
  std::time_t revoked_at = 0;
};

struct Registry {
  std::uint64_t next_serial = 1;
  std::vector<Entry> entries;
  Entry* find(const std::string& name) {
    for (auto& e : entries)
      if (e.name == name) return &e;
    return nullptr;
  }
};

fs::path registry_path(const fs::path& dir) { return dir / "ca" / "identities.json"; }

void save(const fs::path& dir, const Registry& registry) {
  nlohmann::json j;
  j["next_serial"] = registry.next_serial;
  j["identities"] = nlohmann::json::array();
  for (const auto& e : registry.entries)
    j["identities"].push_back({{"name", e.name},
                               {"role", std::string(role_name(e.role))},
                               {"serial", e.serial},
                               {"not_before", iso_time(e.not_before)},
                               {"not_after", iso_time(e.not_after)},
                               {"not_before_unix", e.not_before},
                               {"not_after_unix", e.not_after},
                               {"revoked", e.revoked},
                               {"revoked_at_unix", e.revoked_at}});
  write_secret(registry_path(dir), j.dump(2) + "\n");
}

Registry parse_registry(std::string_view text, const fs::path& path) {
  const std::string where = path.string() + ": ";
  Registry registry;
  try {
    const auto j = formats::parse_json_text(text, where, 16);
    const formats::JsonFields<nlohmann::json> f(j, where);
    registry.next_serial = f.unsigned_integer("next_serial");
    const auto& identities = f.list("identities");
    for (std::size_t i = 0; i < identities.size(); ++i) {
      const auto e = f.element("identities", i);
      Entry entry;
      entry.name = e.string("name");
      entry.role = role_from_name(e.string("role"));
      entry.serial = e.unsigned_integer("serial");
      entry.not_before = static_cast<std::time_t>(e.integer("not_before_unix"));
      entry.not_after = static_cast<std::time_t>(e.integer("not_after_unix"));
      entry.revoked = e.boolean("revoked");
      entry.revoked_at = static_cast<std::time_t>(e.integer("revoked_at_unix"));
      registry.entries.push_back(entry);
    }
  } catch (const formats::JsonFieldError& e) {
    throw SecurityError(fmt::format("{} (the key folder's registry is damaged)", e.what()));
  }
  return registry;
}

Registry load(const fs::path& dir) {
  const fs::path path = registry_path(dir);
  return parse_registry(read_key_file(path, "key folder registry"), path);
}

struct Cas {
  CertificatePtr identity_ca, permissions_ca;
  PrivateKeyPtr identity_key, permissions_key;
};

Cas load_cas(const fs::path& dir) {
  if (!fs::is_directory(dir / "ca"))
    throw SecurityError(fmt::format("{} is not a key folder made by `explica dds keys init` (no ca/ folder)",
                                    dir.string()));
  Cas cas;
  cas.identity_ca = load_certificate(dir / files::kIdentityCa, "identity CA certificate");
  cas.permissions_ca = load_certificate(dir / files::kPermissionsCa, "permissions CA certificate");
  cas.identity_key = load_private_key(dir / "ca" / "identity_ca.key", "identity CA private key");
  cas.permissions_key = load_private_key(dir / "ca" / "permissions_ca.key", "permissions CA private key");
  if (!key_matches(*cas.identity_ca, *cas.identity_key))
    throw SecurityError(fmt::format("{} is not the private key of {}", (dir / "ca" / "identity_ca.key").string(),
                                    (dir / files::kIdentityCa).string()));
  if (!key_matches(*cas.permissions_ca, *cas.permissions_key))
    throw SecurityError(fmt::format("{} is not the private key of {}",
                                    (dir / "ca" / "permissions_ca.key").string(),
                                    (dir / files::kPermissionsCa).string()));
  return cas;
}

// The Cyclone config equivalent of --secure, for Cyclone's own tools (CYCLONEDDS_URI).
std::string cyclone_config(const fs::path& folder) {
  const fs::path f = fs::absolute(folder);
  const auto uri = [&](const char* name) { return "file:" + (f / name).string(); };
  const std::string library = EXPLICA_DDS_SECURITY_LIBRARY_DIR;
  return fmt::format(R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- DDS Security settings of identity {name} for Cyclone's own tools (made by `explica dds keys`;
     explica itself takes --secure {folder}).  Paths are absolute: remake after moving the folder. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="{lib}/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>{ca}</IdentityCA>
        <IdentityCertificate>{cert}</IdentityCertificate>
        <PrivateKey>{key}</PrivateKey>
        <CRL>{crl}</CRL>
      </Authentication>
      <Cryptographic>
        <Library path="{lib}/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
      <AccessControl>
        <Library path="{lib}/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>{pca}</PermissionsCA>
        <Governance>{gov}</Governance>
        <Permissions>{perm}</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
)",
                     fmt::arg("name", folder.filename().string()), fmt::arg("folder", folder.string()),
                     fmt::arg("lib", library), fmt::arg("ca", uri(files::kIdentityCa)),
                     fmt::arg("cert", uri(files::kCertificate)), fmt::arg("key", uri(files::kPrivateKey)),
                     fmt::arg("crl", uri(files::kCrl)), fmt::arg("pca", uri(files::kPermissionsCa)),
                     fmt::arg("gov", uri(files::kGovernance)), fmt::arg("perm", uri(files::kPermissions)));
}

// Rewrites the documents and the CRL from the registry and copies every public file into
// every identity folder.
void publish(const fs::path& dir, const Registry& registry, const Cas& cas) {
  std::vector<Grant> grants;
  std::vector<Revocation> revoked;
  for (const auto& e : registry.entries) {
    if (e.revoked) {
      revoked.push_back({e.serial, e.revoked_at});
      continue;
    }
    grants.push_back({e.name, subject_for({e.name, e.role}), e.role, e.not_before, e.not_after});
  }
  const std::string governance = governance_xml();
  const std::string permissions = permissions_xml(grants);
  const std::time_t t = now();
  const std::string crl =
      make_crl_pem(revoked, *cas.identity_ca, *cas.identity_key, t, not_after_of(*cas.identity_ca));
  const std::string governance_signed = sign_smime(governance, *cas.permissions_ca, *cas.permissions_key);
  const std::string permissions_signed = sign_smime(permissions, *cas.permissions_ca, *cas.permissions_key);
  const std::string identity_ca = certificate_pem(*cas.identity_ca);
  const std::string permissions_ca = certificate_pem(*cas.permissions_ca);

  write_public(dir / "governance.xml", governance);
  write_public(dir / "permissions.xml", permissions);
  for (const auto& e : registry.entries) {
    const fs::path folder = dir / e.name;
    if (!fs::is_directory(folder)) continue;  // an identity folder moved away: nothing to update
    write_public(folder / files::kIdentityCa, identity_ca);
    write_public(folder / files::kPermissionsCa, permissions_ca);
    write_public(folder / files::kGovernance, governance_signed);
    write_public(folder / files::kPermissions, permissions_signed);
    write_public(folder / files::kCrl, crl);
    write_public(folder / files::kCycloneConfig, cyclone_config(folder));
  }
  // The folder's own copies last: a failure above leaves the old set in place.
  write_public(dir / files::kGovernance, governance_signed);
  write_public(dir / files::kPermissions, permissions_signed);
  write_public(dir / files::kCrl, crl);
}

fs::path make_identity(const fs::path& dir, Registry& registry, const Cas& cas, const IdentitySpec& spec,
                       const IdentityTerms& terms) {
  if (registry.find(spec.name))
    throw SecurityError(fmt::format("identity '{}' already exists in {} (revoke it, then add another name)",
                                    spec.name, dir.string()));
  const fs::path folder = dir / spec.name;
  if (fs::exists(folder))
    throw SecurityError(fmt::format("{} already exists; not overwriting it", folder.string()));
  Entry entry;
  entry.name = spec.name;
  entry.role = spec.role;
  entry.serial = registry.next_serial++;
  const std::time_t t = now();
  entry.not_after = terms.expires ? *terms.expires : t + static_cast<std::time_t>(terms.days) * kDay;
  entry.not_before = std::min(t - kClockSkew, entry.not_after - kDay);
  if (entry.not_after > not_after_of(*cas.identity_ca))
    throw SecurityError(fmt::format("identity '{}' would outlive the identity CA (valid until {}); choose fewer --days",
                                    spec.name, iso_time(not_after_of(*cas.identity_ca))));
  const PrivateKeyPtr key = generate_private_key();
  const CertificatePtr certificate = make_identity_certificate(
      *key, subject_for(spec), entry.serial, {entry.not_before, entry.not_after}, *cas.identity_ca, *cas.identity_key);
  fs::create_directory(folder);
  fs::permissions(folder, fs::perms::owner_all);
  write_secret(folder / files::kPrivateKey, private_key_pem(*key));
  write_public(folder / files::kCertificate, certificate_pem(*certificate));
  registry.entries.push_back(entry);
  return folder;
}

}  // namespace

std::size_t check_key_registry(std::string_view text, const fs::path& path) {
  return parse_registry(text, path).entries.size();
}

IdentitySpec parse_identity_spec(const std::string& text) {
  IdentitySpec spec;
  const auto colon = text.find(':');
  spec.name = text.substr(0, colon);
  const bool valid_name =
      !spec.name.empty() && spec.name.size() <= 64 && std::isalnum(static_cast<unsigned char>(spec.name[0])) &&
      spec.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") ==
          std::string::npos &&
      spec.name != "ca";
  if (!valid_name)
    throw SecurityError(fmt::format("identity name '{}': want 1..64 of A-Z a-z 0-9 . _ -, starting with a letter or "
                                    "digit, not 'ca'",
                                    spec.name));
  if (colon != std::string::npos) {
    spec.role = role_from_name(text.substr(colon + 1));
  } else if (spec.name == "coordinator") {
    spec.role = Role::Coordinator;
  } else if (spec.name.rfind("worker", 0) == 0) {
    spec.role = Role::Worker;
  }
  return spec;
}

std::vector<fs::path> init_key_folder(const fs::path& dir, const std::vector<IdentitySpec>& identities,
                                      const IdentityTerms& terms) {
  if (identities.empty()) throw SecurityError("--hosts lists no identity");
  for (std::size_t i = 0; i < identities.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (identities[i].name == identities[k].name)
        throw SecurityError(fmt::format("--hosts names '{}' twice", identities[i].name));
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw SecurityError(fmt::format("{} exists and is not an empty folder; not overwriting keys (use `explica dds "
                                    "keys add` to add an identity)",
                                    dir.string()));
  fs::create_directories(dir / "ca");
  fs::permissions(dir / "ca", fs::perms::owner_all);
  const std::time_t t = now();
  Cas cas;
  cas.identity_key = generate_private_key();
  cas.permissions_key = generate_private_key();
  const Validity ca_validity{t - kClockSkew, t + kCaLifetime};
  Registry registry;
  cas.identity_ca = make_ca_certificate(*cas.identity_key, fmt::format("CN=explica identity CA,O={}", kOrganization),
                                        registry.next_serial++, ca_validity);
  cas.permissions_ca = make_ca_certificate(
      *cas.permissions_key, fmt::format("CN=explica permissions CA,O={}", kOrganization), registry.next_serial++,
      ca_validity);
  write_secret(dir / "ca" / "identity_ca.key", private_key_pem(*cas.identity_key));
  write_secret(dir / "ca" / "permissions_ca.key", private_key_pem(*cas.permissions_key));
  write_public(dir / files::kIdentityCa, certificate_pem(*cas.identity_ca));
  write_public(dir / files::kPermissionsCa, certificate_pem(*cas.permissions_ca));
  std::vector<fs::path> folders;
  for (const auto& spec : identities) folders.push_back(make_identity(dir, registry, cas, spec, terms));
  save(dir, registry);
  publish(dir, registry, cas);
  return folders;
}

fs::path add_identity(const fs::path& dir, const IdentitySpec& identity, const IdentityTerms& terms) {
  const Cas cas = load_cas(dir);
  Registry registry = load(dir);
  const fs::path folder = make_identity(dir, registry, cas, identity, terms);
  save(dir, registry);
  publish(dir, registry, cas);
  return folder;
}

void revoke_identity(const fs::path& dir, const std::string& name) {
  const Cas cas = load_cas(dir);
  Registry registry = load(dir);
  Entry* entry = registry.find(name);
  if (!entry) throw SecurityError(fmt::format("no identity '{}' in {}", name, dir.string()));
  if (entry->revoked) throw SecurityError(fmt::format("identity '{}' is already revoked", name));
  entry->revoked = true;
  entry->revoked_at = now();
  save(dir, registry);
  publish(dir, registry, cas);
}

}  // namespace explica::security
