// Checking an identity folder and turning it into DDS Security participant properties
// (secure_participant.hpp).
#include "pipelines/security/secure_participant.hpp"

#include <fmt/core.h>

#include <chrono>

#include "pipelines/dds/dds_topics.hpp"
#include "pipelines/security/key_folder.hpp"
#include "pipelines/security/key_material.hpp"

namespace explica::security {
namespace fs = std::filesystem;

namespace {

std::string plugin(const char* name) {
  const fs::path path = fs::path(EXPLICA_DDS_SECURITY_LIBRARY_DIR) / name;
  if (!fs::exists(path))
    throw SecurityError(fmt::format("the DDS Security plugin {} is missing (Debian package libddsc0debian)",
                                    path.string()));
  return path.string();
}

}  // namespace

SecureIdentity load_secure_identity(const fs::path& folder_in, std::time_t now) {
  std::error_code ec;
  const fs::path folder = fs::absolute(folder_in, ec);
  if (!fs::is_directory(folder))
    throw SecurityError(fmt::format("{}: no such folder (make one with `explica dds keys init`)",
                                    folder_in.string()));
  if (fs::is_directory(folder / "ca") && !fs::exists(folder / files::kCertificate))
    throw SecurityError(fmt::format("{}: this is a whole key folder; pass one identity's folder, "
                                    "{}/NAME",
                                    folder_in.string(), folder_in.string()));
  const auto file = [&](const char* name) { return folder / name; };
  const auto identity_ca = load_certificate(file(files::kIdentityCa), "identity CA certificate");
  const auto certificate = load_certificate(file(files::kCertificate), "identity certificate");
  const auto key = load_private_key(file(files::kPrivateKey), "private key");
  const auto permissions_ca = load_certificate(file(files::kPermissionsCa), "permissions CA certificate");
  const std::string crl = read_key_file(file(files::kCrl), "certificate revocation list");
  const std::string governance = read_key_file(file(files::kGovernance), "governance document");
  const std::string permissions = read_key_file(file(files::kPermissions), "permissions document");

  verify_identity(*certificate, file(files::kCertificate), *identity_ca, file(files::kIdentityCa), crl, now);
  if (!key_matches(*certificate, *key))
    throw SecurityError(fmt::format("private key {} is not the key of identity certificate {}",
                                    file(files::kPrivateKey).string(), file(files::kCertificate).string()));
  verify_smime(governance, file(files::kGovernance), *permissions_ca, file(files::kPermissionsCa));
  const std::string granted = verify_smime(permissions, file(files::kPermissions), *permissions_ca,
                                           file(files::kPermissionsCa));
  SecureIdentity identity;
  identity.folder = folder;
  identity.subject = subject_of(*certificate);
  identity.expires = not_after_of(*certificate);
  // explica's documents write a subject exactly as subject_of prints it (key_folder.cpp).
  if (granted.find("<subject_name>" + identity.subject + "</subject_name>") == std::string::npos)
    throw SecurityError(fmt::format("identity {} has no grant in the permissions document {} (revoked, or made "
                                    "for another key folder)",
                                    identity.subject, file(files::kPermissions).string()));

  const auto uri = [&](const char* name) { return "file:" + file(name).string(); };
  identity.properties = {
      {"dds.sec.auth.library.path", plugin("libdds_security_auth.so")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", uri(files::kIdentityCa)},
      {"dds.sec.auth.identity_certificate", uri(files::kCertificate)},
      {"dds.sec.auth.private_key", uri(files::kPrivateKey)},
      {"org.eclipse.cyclonedds.sec.auth.crl", uri(files::kCrl)},
      {"dds.sec.crypto.library.path", plugin("libdds_security_crypto.so")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.access.library.path", plugin("libdds_security_ac.so")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", uri(files::kPermissionsCa)},
      {"dds.sec.access.governance", uri(files::kGovernance)},
      {"dds.sec.access.permissions", uri(files::kPermissions)},
  };
  return identity;
}

void use_secure_identity(const std::string& folder, const std::string& command, const std::string& role) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  SecureIdentity identity = load_secure_identity(folder, now);
  // A coordinator identity may also work; a worker one may not coordinate; a peer does neither.
  const bool coordinator = identity.subject.find(",OU=coordinator,") != std::string::npos;
  const bool worker = identity.subject.find(",OU=worker,") != std::string::npos;
  if ((role == "worker" && !worker && !coordinator) || (role == "coordinator" && !coordinator))
    throw SecurityError(fmt::format("{}: identity {} may not act as a {} (permissions by role: a worker needs a "
                                    "worker identity, `explica dds keys add DIR NAME:worker`; only a coordinator "
                                    "identity hands out work, `NAME:coordinator`)",
                                    folder, identity.subject, role));
  fmt::print(stderr, "{}: DDS Security on, identity {} (certificate valid until {})\n", command, identity.subject,
             iso_time(identity.expires));
  dds::set_process_participant_properties(std::move(identity.properties));
}

}  // namespace explica::security
