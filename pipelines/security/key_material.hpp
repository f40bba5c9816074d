#pragma once
// The cryptographic objects of a key folder, made and checked with OpenSSL's libcrypto (the C
// API of Debian's libssl-dev, not the `openssl` command: no external program whose version or
// output format could change under us, exact control of validity dates — tests need expired
// certificates — and errors we can word ourselves).
//
// Keys are elliptic-curve P-256 (prime256v1), one of the two kinds Cyclone's builtin
// authentication plugin accepts (the other is RSA-2048); they are faster to make and to
// handshake with.  Certificates are X.509 v3 signed with SHA-256; the CAs are self-signed,
// because Cyclone 0.10 verifies an identity against its one configured CA and no chain.
// Governance and permissions documents are signed by the permissions CA as S/MIME
// (multipart/signed, detached, signer certificate included) as the DDS Security spec asks.
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace explica::security {

// Every failure of making or checking key material; the message names the file and what is
// wrong with it.  `explica` exits 2 on it (bad input).
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Owned OpenSSL objects (opaque here, so this header stays free of OpenSSL's).
struct PrivateKey;
struct Certificate;
using PrivateKeyPtr = std::shared_ptr<PrivateKey>;
using CertificatePtr = std::shared_ptr<Certificate>;

PrivateKeyPtr generate_private_key();
std::string private_key_pem(const PrivateKey& key);
std::string certificate_pem(const Certificate& certificate);

struct Validity {
  std::time_t not_before = 0;
  std::time_t not_after = 0;
};

// A self-signed CA certificate (basicConstraints CA:TRUE, keyCertSign + cRLSign).
CertificatePtr make_ca_certificate(const PrivateKey& key, const std::string& subject, std::uint64_t serial,
                                   Validity validity);
// An identity certificate for `key`'s public half, issued by the CA.
CertificatePtr make_identity_certificate(const PrivateKey& key, const std::string& subject, std::uint64_t serial,
                                         Validity validity, const Certificate& ca, const PrivateKey& ca_key);

struct Revocation {
  std::uint64_t serial = 0;
  std::time_t when = 0;
};
// A CRL of the CA listing `revoked` (possibly none); valid from `now` until `next_update`.
std::string make_crl_pem(const std::vector<Revocation>& revoked, const Certificate& ca, const PrivateKey& ca_key,
                         std::time_t now, std::time_t next_update);

// `document` signed by `signer` as S/MIME (multipart/signed, text/plain content, detached).
std::string sign_smime(const std::string& document, const Certificate& signer, const PrivateKey& signer_key);

// Loading, each with a message naming `path` when it is missing, unreadable or not what it
// should be.
std::string read_key_file(const std::filesystem::path& path, const std::string& what);
CertificatePtr load_certificate(const std::filesystem::path& path, const std::string& what);
PrivateKeyPtr load_private_key(const std::filesystem::path& path, const std::string& what);

// Subject in the RFC 2253 form Cyclone compares permission grants with ("CN=a,OU=peer,O=explica").
std::string subject_of(const Certificate& certificate);
std::time_t not_after_of(const Certificate& certificate);
std::uint64_t serial_of(const Certificate& certificate);
bool key_matches(const Certificate& certificate, const PrivateKey& key);

// Throws SecurityError unless `certificate` (read from `path`) was issued by `ca` (read from
// `ca_path`), is inside its validity period at `now` and is not on the CRL (crl_pem; empty =
// no CRL): "wrong CA", "expired on ...", "not valid before ...", "revoked on ...".
void verify_identity(const Certificate& certificate, const std::filesystem::path& path, const Certificate& ca,
                     const std::filesystem::path& ca_path, const std::string& crl_pem, std::time_t now);

// The signed content of an S/MIME document (from `path`) after checking it was signed by
// `ca`; throws SecurityError naming the file otherwise.
std::string verify_smime(const std::string& smime, const std::filesystem::path& path, const Certificate& ca,
                         const std::filesystem::path& ca_path);

// "2027-12-16T05:40:00Z"
std::string iso_time(std::time_t t);

}  // namespace explica::security
