// Keys, certificates, CRLs and S/MIME signatures with OpenSSL's libcrypto (see key_material.hpp
// for why the C API and why P-256).
#include "pipelines/security/key_material.hpp"

#include <fmt/core.h>
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "formats/text_file.hpp"

namespace explica::security {

struct PrivateKey {
  EVP_PKEY* key = nullptr;
  ~PrivateKey() { EVP_PKEY_free(key); }
};
struct Certificate {
  X509* cert = nullptr;
  ~Certificate() { X509_free(cert); }
};

namespace {

// The last OpenSSL error, for messages ("" when the queue is empty).
std::string openssl_error() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

[[noreturn]] void fail(const std::string& what) {
  const std::string detail = openssl_error();
  throw SecurityError(detail.empty() ? what : what + " (" + detail + ")");
}

struct BioDeleter {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
using Bio = std::unique_ptr<BIO, BioDeleter>;

Bio memory_bio() {
  Bio bio(BIO_new(BIO_s_mem()));
  if (!bio) fail("OpenSSL: out of memory");
  return bio;
}
Bio memory_bio(const std::string& text) {
  Bio bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!bio) fail("OpenSSL: out of memory");
  return bio;
}
std::string bio_text(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// Subjects are written "CN=a,OU=peer,O=explica" (validated names: no commas, '=' or quotes).
X509_NAME* name_from(const std::string& subject) {
  X509_NAME* name = X509_NAME_new();
  if (!name) fail("OpenSSL: out of memory");
  // X.509 names list the most significant part first (O, then OU, then CN); the text gives
  // the RFC 2253 order (CN first), so entries are added from the back.
  std::vector<std::pair<std::string, std::string>> parts;
  std::stringstream in(subject);
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto eq = part.find('=');
    if (eq == std::string::npos) throw SecurityError("subject '" + subject + "' is not FIELD=VALUE,...");
    parts.emplace_back(part.substr(0, eq), part.substr(eq + 1));
  }
  for (auto it = parts.rbegin(); it != parts.rend(); ++it)
    if (!X509_NAME_add_entry_by_txt(name, it->first.c_str(), MBSTRING_UTF8,
                                    reinterpret_cast<const unsigned char*>(it->second.c_str()), -1, -1, 0)) {
      X509_NAME_free(name);
      fail("OpenSSL: bad subject field '" + it->first + "'");
    }
  return name;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext || !X509_add_ext(cert, ext, -1)) {
    X509_EXTENSION_free(ext);
    fail(fmt::format("OpenSSL: adding extension {}", value));
  }
  X509_EXTENSION_free(ext);
}

CertificatePtr make_certificate(const PrivateKey& key, const std::string& subject, std::uint64_t serial,
                                Validity validity, X509* issuer, EVP_PKEY* issuer_key, bool is_ca) {
  auto result = std::make_shared<Certificate>();
  X509* cert = result->cert = X509_new();
  if (!cert) fail("OpenSSL: out of memory");
  X509_set_version(cert, 2);  // v3
  ASN1_INTEGER_set_uint64(X509_get_serialNumber(cert), serial);
  if (!ASN1_TIME_set(X509_getm_notBefore(cert), validity.not_before) ||
      !ASN1_TIME_set(X509_getm_notAfter(cert), validity.not_after))
    fail("OpenSSL: setting the validity period");
  X509_NAME* name = name_from(subject);
  X509_set_subject_name(cert, name);
  X509_set_issuer_name(cert, issuer ? X509_get_subject_name(issuer) : name);
  X509_NAME_free(name);
  X509_set_pubkey(cert, key.key);
  X509* signer = issuer ? issuer : cert;
  if (is_ca) {
    add_extension(cert, signer, NID_basic_constraints, "critical,CA:TRUE");
    add_extension(cert, signer, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_extension(cert, signer, NID_basic_constraints, "critical,CA:FALSE");
    add_extension(cert, signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_extension(cert, signer, NID_subject_key_identifier, "hash");
  if (!X509_sign(cert, issuer_key ? issuer_key : key.key, EVP_sha256())) fail("OpenSSL: signing a certificate");
  return result;
}

std::time_t asn1_to_time(const ASN1_TIME* t) {
  struct tm parts {};
  if (!ASN1_TIME_to_tm(t, &parts)) return 0;
  return timegm(&parts);
}

}  // namespace

PrivateKeyPtr generate_private_key() {
  auto key = std::make_shared<PrivateKey>();
  key->key = EVP_EC_gen("P-256");
  if (!key->key) fail("OpenSSL: generating a P-256 key");
  return key;
}

std::string private_key_pem(const PrivateKey& key) {
  Bio bio = memory_bio();
  if (!PEM_write_bio_PrivateKey(bio.get(), key.key, nullptr, nullptr, 0, nullptr, nullptr))
    fail("OpenSSL: writing a private key");
  return bio_text(bio.get());
}

std::string certificate_pem(const Certificate& certificate) {
  Bio bio = memory_bio();
  if (!PEM_write_bio_X509(bio.get(), certificate.cert)) fail("OpenSSL: writing a certificate");
  return bio_text(bio.get());
}

CertificatePtr make_ca_certificate(const PrivateKey& key, const std::string& subject, std::uint64_t serial,
                                   Validity validity) {
  return make_certificate(key, subject, serial, validity, nullptr, nullptr, true);
}

CertificatePtr make_identity_certificate(const PrivateKey& key, const std::string& subject, std::uint64_t serial,
                                         Validity validity, const Certificate& ca, const PrivateKey& ca_key) {
  return make_certificate(key, subject, serial, validity, ca.cert, ca_key.key, false);
}

std::string make_crl_pem(const std::vector<Revocation>& revoked, const Certificate& ca, const PrivateKey& ca_key,
                         std::time_t now, std::time_t next_update) {
  X509_CRL* crl = X509_CRL_new();
  if (!crl) fail("OpenSSL: out of memory");
  std::unique_ptr<X509_CRL, void (*)(X509_CRL*)> owner(crl, X509_CRL_free);
  X509_CRL_set_version(crl, 1);  // v2
  X509_CRL_set_issuer_name(crl, X509_get_subject_name(ca.cert));
  ASN1_TIME* last = ASN1_TIME_set(nullptr, now);
  ASN1_TIME* next = ASN1_TIME_set(nullptr, next_update);
  X509_CRL_set1_lastUpdate(crl, last);
  X509_CRL_set1_nextUpdate(crl, next);
  ASN1_TIME_free(last);
  ASN1_TIME_free(next);
  for (const auto& r : revoked) {
    X509_REVOKED* entry = X509_REVOKED_new();
    ASN1_INTEGER* serial = ASN1_INTEGER_new();
    ASN1_INTEGER_set_uint64(serial, r.serial);
    X509_REVOKED_set_serialNumber(entry, serial);
    ASN1_INTEGER_free(serial);
    ASN1_TIME* when = ASN1_TIME_set(nullptr, r.when);
    X509_REVOKED_set_revocationDate(entry, when);
    ASN1_TIME_free(when);
    X509_CRL_add0_revoked(crl, entry);
  }
  X509_CRL_sort(crl);
  if (!X509_CRL_sign(crl, ca_key.key, EVP_sha256())) fail("OpenSSL: signing the CRL");
  Bio bio = memory_bio();
  if (!PEM_write_bio_X509_CRL(bio.get(), crl)) fail("OpenSSL: writing the CRL");
  return bio_text(bio.get());
}

std::string sign_smime(const std::string& document, const Certificate& signer, const PrivateKey& signer_key) {
  // What `openssl smime -sign -text` makes: multipart/signed, the content as text/plain, the
  // signer's certificate included (Cyclone verifies against its own copy of the CA).
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in = memory_bio(document);
  PKCS7* p7 = PKCS7_sign(signer.cert, signer_key.key, nullptr, in.get(), flags);
  if (!p7) fail("OpenSSL: signing a document");
  std::unique_ptr<PKCS7, void (*)(PKCS7*)> owner(p7, PKCS7_free);
  Bio out = memory_bio();
  Bio again = memory_bio(document);
  if (!SMIME_write_PKCS7(out.get(), p7, again.get(), flags)) fail("OpenSSL: writing an S/MIME document");
  return bio_text(out.get());
}

std::string read_key_file(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status))
    throw SecurityError(fmt::format("{} {} is missing", what, path.string()));
  if (!std::filesystem::is_regular_file(status))
    throw SecurityError(fmt::format("{} {} is unreadable: not a regular file", what, path.string()));
  std::string text;
  try {  // the one reader (formats/text_file.hpp); a key or certificate is a few KB
    text = formats::read_text_file(path.string(), "key file", std::size_t{1} << 20);
  } catch (const formats::TextFileError& e) {
    throw SecurityError(fmt::format("{} {} is unreadable: {}", what, path.string(), e.reason()));
  }
  if (text.empty()) throw SecurityError(fmt::format("{} {} is empty", what, path.string()));
  return text;
}

CertificatePtr load_certificate(const std::filesystem::path& path, const std::string& what) {
  const std::string text = read_key_file(path, what);
  Bio bio = memory_bio(text);
  auto result = std::make_shared<Certificate>();
  result->cert = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr);
  if (!result->cert) {
    ERR_clear_error();
    throw SecurityError(fmt::format("{} {} is not a PEM X.509 certificate", what, path.string()));
  }
  return result;
}

PrivateKeyPtr load_private_key(const std::filesystem::path& path, const std::string& what) {
  const std::string text = read_key_file(path, what);
  Bio bio = memory_bio(text);
  auto result = std::make_shared<PrivateKey>();
  result->key = PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, const_cast<char*>(""));
  if (!result->key) {
    ERR_clear_error();
    throw SecurityError(fmt::format("{} {} is not an unencrypted PEM private key", what, path.string()));
  }
  return result;
}

std::string subject_of(const Certificate& certificate) {
  Bio bio = memory_bio();
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(certificate.cert), 0, XN_FLAG_RFC2253);
  return bio_text(bio.get());
}

std::time_t not_after_of(const Certificate& certificate) { return asn1_to_time(X509_get0_notAfter(certificate.cert)); }

std::uint64_t serial_of(const Certificate& certificate) {
  std::uint64_t serial = 0;
  ASN1_INTEGER_get_uint64(&serial, X509_get0_serialNumber(certificate.cert));
  return serial;
}

bool key_matches(const Certificate& certificate, const PrivateKey& key) {
  const bool match = X509_check_private_key(certificate.cert, key.key) == 1;
  ERR_clear_error();
  return match;
}

namespace {

// X509_verify_cert of `certificate` against `ca` (and the CRL when given) at `now`; the error.
int verify_error(const Certificate& certificate, const Certificate& ca, X509_CRL* crl, std::time_t now) {
  X509_STORE* store = X509_STORE_new();
  std::unique_ptr<X509_STORE, void (*)(X509_STORE*)> store_owner(store, X509_STORE_free);
  X509_STORE_add_cert(store, ca.cert);
  if (crl) X509_STORE_add_crl(store, crl);
  X509_STORE_CTX* ctx = X509_STORE_CTX_new();
  std::unique_ptr<X509_STORE_CTX, void (*)(X509_STORE_CTX*)> ctx_owner(ctx, X509_STORE_CTX_free);
  X509_STORE_CTX_init(ctx, store, certificate.cert, nullptr);
  if (crl) X509_STORE_CTX_set_flags(ctx, X509_V_FLAG_CRL_CHECK);
  X509_STORE_CTX_set_time(ctx, 0, now);
  const int error = X509_verify_cert(ctx) == 1 ? X509_V_OK : X509_STORE_CTX_get_error(ctx);
  ERR_clear_error();
  return error;
}

}  // namespace

void verify_identity(const Certificate& certificate, const std::filesystem::path& path, const Certificate& ca,
                     const std::filesystem::path& ca_path, const std::string& crl_pem, std::time_t now) {
  const std::string subject = subject_of(certificate);
  // First issuer and dates alone, so that a wrong CA is named as such rather than as a CRL
  // that does not fit it; then the CRL.
  int error = verify_error(certificate, ca, nullptr, now);
  if (error == X509_V_OK && !crl_pem.empty()) {
    Bio bio = memory_bio(crl_pem);
    X509_CRL* crl = PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr);
    if (!crl) {
      ERR_clear_error();
      throw SecurityError("the certificate revocation list is not a PEM X.509 CRL");
    }
    std::unique_ptr<X509_CRL, void (*)(X509_CRL*)> crl_owner(crl, X509_CRL_free);
    if (X509_CRL_verify(crl, X509_get0_pubkey(ca.cert)) != 1) {
      ERR_clear_error();
      throw SecurityError(fmt::format("the certificate revocation list was not signed by the identity CA {} (wrong CA)",
                                      ca_path.string()));
    }
    error = verify_error(certificate, ca, crl, now);
  }
  switch (error) {
    case X509_V_OK:
      return;
    case X509_V_ERR_CERT_HAS_EXPIRED:
      throw SecurityError(fmt::format("identity certificate {} ({}) expired on {}", path.string(), subject,
                                      iso_time(not_after_of(certificate))));
    case X509_V_ERR_CERT_NOT_YET_VALID:
      throw SecurityError(fmt::format("identity certificate {} ({}) is not valid yet (valid from {})", path.string(),
                                      subject, iso_time(asn1_to_time(X509_get0_notBefore(certificate.cert)))));
    case X509_V_ERR_CERT_REVOKED:
      throw SecurityError(fmt::format("identity certificate {} ({}) is revoked (listed in the CRL)", path.string(),
                                      subject));
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY:
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT:
    case X509_V_ERR_CERT_SIGNATURE_FAILURE:
    case X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT:
      throw SecurityError(fmt::format("identity certificate {} ({}) was not issued by the identity CA {} (wrong CA)",
                                      path.string(), subject, ca_path.string()));
    case X509_V_ERR_CRL_HAS_EXPIRED:
      throw SecurityError("the certificate revocation list has expired (make a new one: `explica dds keys revoke`)");
    case X509_V_ERR_CRL_NOT_YET_VALID:
      throw SecurityError("the certificate revocation list is not valid yet (is this host's clock behind?)");
    default:
      throw SecurityError(fmt::format("identity certificate {} ({}) does not verify against {}: {}", path.string(),
                                      subject, ca_path.string(), X509_verify_cert_error_string(error)));
  }
}

std::string verify_smime(const std::string& smime, const std::filesystem::path& path, const Certificate& ca,
                         const std::filesystem::path& ca_path) {
  Bio in = memory_bio(smime);
  BIO* content = nullptr;
  PKCS7* p7 = SMIME_read_PKCS7(in.get(), &content);
  Bio content_owner(content);
  if (!p7) {
    ERR_clear_error();
    throw SecurityError(fmt::format("{} is not an S/MIME signed document", path.string()));
  }
  std::unique_ptr<PKCS7, void (*)(PKCS7*)> owner(p7, PKCS7_free);
  X509_STORE* store = X509_STORE_new();
  std::unique_ptr<X509_STORE, void (*)(X509_STORE*)> store_owner(store, X509_STORE_free);
  X509_STORE_add_cert(store, ca.cert);
  // The permissions CA signs documents with its own (CA) certificate: no purpose check.
  X509_STORE_set_purpose(store, X509_PURPOSE_ANY);
  Bio out = memory_bio();
  if (PKCS7_verify(p7, nullptr, store, content, out.get(), PKCS7_TEXT) != 1) {
    ERR_clear_error();
    throw SecurityError(fmt::format("{} is not signed by the permissions CA {} (wrong CA or altered document)",
                                    path.string(), ca_path.string()));
  }
  return bio_text(out.get());
}

std::string iso_time(std::time_t t) {
  struct tm parts {};
  gmtime_r(&t, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &parts);
  return text;
}

}  // namespace explica::security
