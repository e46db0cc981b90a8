#pragma once

// Private to security/: the few OpenSSL operations a DDS Security deployment needs (keys,
// X.509 certificates, S/MIME signatures), each owning its OpenSSL objects and turning
// OpenSSL's error queue into a message. No vendor DDS code: both vendors do the same checks
// inside their plugins, with vaguer errors.

#include <openssl/evp.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include <sys/types.h>

#include <cstddef>
#include <ctime>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace riderless::security::pki {

struct Free {
  void operator()(X509* p) const { X509_free(p); }
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509_NAME* p) const { X509_NAME_free(p); }
};
using Certificate = std::unique_ptr<X509, Free>;
using Key = std::unique_ptr<EVP_PKEY, Free>;
using Name = std::unique_ptr<X509_NAME, Free>;

/// Initialises OpenSSL without its atexit clean-up; every entry point of security/ calls it
/// first. Cyclone DDS's security plugins free OpenSSL objects when the domain goes down in
/// Cyclone's own exit handler; had our checks initialised OpenSSL first, its clean-up would
/// run before that one, and the process would crash on exit (measured: every secure Cyclone
/// DDS process, exit status 139).
void InitOpenSsl();

/// The last OpenSSL error as text ("" when the queue is empty); clears the queue.
std::string LastError();

/// A new ECDSA P-256 key (both vendors' PKI-DH plugins take it).
Key NewKey();

/// A distinguished name from (attribute, value) pairs in certificate (DER) order, e.g.
/// {{"O", "riderless"}, {"CN", "plant"}}.
Name MakeName(const std::vector<std::pair<std::string, std::string>>& rdns);
/// "CN=plant,O=riderless": RFC 2253 order (the last RDN first), no spaces — the form both
/// vendors accept in a permissions file's <subject_name>; Fast DDS 2.9 compares it in order.
std::string NameString(const X509_NAME* name);
/// SHA-256 of the name's DER encoding: what DDS Security (9.3.3) derives the participant's
/// GUID prefix from, GUID[0] = 0x80 | hash[0] >> 1, in Fast DDS and Cyclone DDS alike.
std::vector<unsigned char> NameHash(const X509_NAME* name);

struct Validity {
  std::time_t not_before;
  std::time_t not_after;
};

/// A certificate for `subject`'s `key`, issued by `issuer_name` signed with `issuer_key`
/// (itself for a CA: pass the same name and key). `ca` sets basicConstraints CA:TRUE.
Certificate IssueCertificate(const X509_NAME* subject, EVP_PKEY* key, const X509_NAME* issuer_name,
                             EVP_PKEY* issuer_key, const Validity& validity, bool ca);

/// PEM files. Writing a key makes the file 0600 before the key is written.
/// The last OpenSSL error added to `what`, thrown as SecurityError.
[[noreturn]] void Fail(const std::string& what);

/// The most a deployment's file may hold (the largest, a signed permissions document of
/// many topics, is a few KiB; a revocation list of thousands of serials is well under this).
inline constexpr std::size_t kMaxFileBytes = 1 << 20;

/// The whole file; SecurityError "<path>: missing or unreadable", or over kMaxFileBytes.
std::string ReadFileOrThrow(const std::string& path);

/// These three create `path` as a new file (O_EXCL, O_NOFOLLOW) with its mode (keys 0600) and
/// throw SecurityError if it exists already or cannot be written.
void WriteNewFile(const std::string& path, const std::string& text, mode_t mode);
void WritePem(const std::string& path, X509* cert);
void WritePem(const std::string& path, EVP_PKEY* key);
/// Reading throws SecurityError naming the file and what is wrong with it.
Certificate ReadCertificate(const std::string& path);
Key ReadKey(const std::string& path);

/// The certificate's validity as times; ISO-8601 UTC text for messages.
Validity ValidityOf(const X509* cert);
std::string IsoTime(std::time_t t);

/// Whether `cert` chains to `ca` at time `now`; the OpenSSL reason otherwise.
std::string VerifyIssuedBy(X509* cert, X509* ca, std::time_t now);

/// `document` signed by `signer` (S/MIME, detached, text), as DDS Security governance and
/// permissions files are: what `openssl smime -sign -text` writes.
std::string SignSmime(std::string_view document, X509* signer, EVP_PKEY* key);

/// The signed document inside an S/MIME file, verified against `ca`; throws SecurityError
/// "<path>: <fault>" when it does not parse or its signature does not verify.
std::string VerifySmime(const std::string& path, X509* ca);

}  // namespace riderless::security::pki
