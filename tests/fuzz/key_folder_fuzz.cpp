// Fuzz target: the documents of a key folder as explica reads them (pipelines/security/): the
// registry ca/identities.json (JSON, exact types) that `dds keys add|revoke` read, and the PEM
// files an identity folder holds (a certificate, a private key), read through the same loaders
// `--secure DIR` uses.  The input is up to three parts separated by lines "=====": registry,
// certificate, private key.  SecurityError (naming the file) is the expected answer to a broken
// document.
#include <string>

#include "pipelines/security/key_folder.hpp"
#include "pipelines/security/key_material.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::security;
  const auto parts = explica::fuzz::split_parts(explica::fuzz::as_text(data, size), "=====", 3);
  try {
    check_key_registry(parts[0], "keys/ca/identities.json");
  } catch (const SecurityError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  static explica::fuzz::ScratchFile certificate_file("identity.pem"), key_file("identity.key");
  CertificatePtr certificate;
  PrivateKeyPtr key;
  if (parts.size() > 1) {
    try {
      certificate = load_certificate(certificate_file.write(parts[1]), "identity certificate");
      subject_of(*certificate);
      not_after_of(*certificate);
      serial_of(*certificate);
    } catch (const SecurityError&) {
    } catch (const std::exception& e) {
      explica::fuzz::other_exception(e);
    }
  }
  if (parts.size() > 2) {
    try {
      key = load_private_key(key_file.write(parts[2]), "identity private key");
    } catch (const SecurityError&) {
    } catch (const std::exception& e) {
      explica::fuzz::other_exception(e);
    }
  }
  if (certificate && key) key_matches(*certificate, *key);
  return 0;
}
