#include "revocation.h"

#include <openssl/bn.h>
#include <openssl/pem.h>
#include <openssl/x509v3.h>

#include <algorithm>
#include <memory>

#include "riderless/security/deployment.h"

namespace riderless::security::revocation {
namespace {

struct Free {
  void operator()(X509_CRL* p) const { X509_CRL_free(p); }
  void operator()(BIO* p) const { BIO_free(p); }
  void operator()(BIGNUM* p) const { BN_free(p); }
  void operator()(ASN1_STRING* p) const { ASN1_STRING_free(p); }  // ASN1_TIME, ASN1_INTEGER
  void operator()(X509_REVOKED* p) const { X509_REVOKED_free(p); }
  void operator()(char* p) const { OPENSSL_free(p); }
};
template <typename T>
using Owned = std::unique_ptr<T, Free>;

std::string Hex(const ASN1_INTEGER* serial) {
  Owned<BIGNUM> bn(ASN1_INTEGER_to_BN(serial, nullptr));
  if (!bn) return "";
  Owned<char> hex(BN_bn2hex(bn.get()));
  return hex ? std::string(hex.get()) : "";
}

}  // namespace

std::string SerialOf(X509* cert) { return Hex(X509_get0_serialNumber(cert)); }

std::vector<std::string> ReadRevoked(const std::string& path, X509* ca, std::time_t now) {
  const std::string pem = pki::ReadFileOrThrow(path);
  Owned<BIO> bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Owned<X509_CRL> crl(PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr));
  if (!crl) pki::Fail(path + ": not a PEM X.509 revocation list");
  if (X509_CRL_verify(crl.get(), X509_get0_pubkey(ca)) != 1) {
    pki::Fail(path + ": not signed by the identity CA (changed after signing, or another CA's)");
  }
  // X509_cmp_time: -1 before, 1 after, 0 a time it cannot read (refused too).
  if (X509_cmp_time(X509_CRL_get0_lastUpdate(crl.get()), &now) >= 0) {
    throw SecurityError(path + ": issued in the future by this host's clock, or no readable "
                        "issue time; check the clock (timedatectl)");
  }
  if (const ASN1_TIME* next = X509_CRL_get0_nextUpdate(crl.get());
      next != nullptr && X509_cmp_time(next, &now) <= 0) {
    throw SecurityError(path + ": out of date (its next update, the identity CA's expiry, has "
                        "passed): the deployment's CA has expired; make a new one");
  }
  std::vector<std::string> out;
  const STACK_OF(X509_REVOKED)* revoked = X509_CRL_get_REVOKED(crl.get());
  for (int i = 0; i < sk_X509_REVOKED_num(revoked); ++i) {
    out.push_back(Hex(X509_REVOKED_get0_serialNumber(sk_X509_REVOKED_value(revoked, i))));
  }
  return out;
}

std::string MakeList(X509* ca, EVP_PKEY* ca_key, const std::vector<std::string>& serials,
                     std::time_t now, std::time_t next) {
  Owned<X509_CRL> crl(X509_CRL_new());
  if (!crl || X509_CRL_set_version(crl.get(), 1) != 1 ||
      X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca)) != 1) {
    pki::Fail("making a revocation list failed");
  }
  Owned<ASN1_TIME> last(ASN1_TIME_set(nullptr, now)), upcoming(ASN1_TIME_set(nullptr, next));
  X509_CRL_set1_lastUpdate(crl.get(), last.get());
  X509_CRL_set1_nextUpdate(crl.get(), upcoming.get());
  for (const std::string& hex : serials) {
    BIGNUM* raw = nullptr;
    if (BN_hex2bn(&raw, hex.c_str()) == 0) throw SecurityError("serial '" + hex + "': not hexadecimal");
    Owned<BIGNUM> bn(raw);
    Owned<ASN1_INTEGER> serial(BN_to_ASN1_INTEGER(bn.get(), nullptr));
    Owned<X509_REVOKED> entry(X509_REVOKED_new());
    X509_REVOKED_set_serialNumber(entry.get(), serial.get());
    X509_REVOKED_set_revocationDate(entry.get(), last.get());
    if (X509_CRL_add0_revoked(crl.get(), entry.get()) != 1) pki::Fail("adding a revoked serial failed");
    entry.release();  // owned by the list now
  }
  X509_CRL_sort(crl.get());
  if (X509_CRL_sign(crl.get(), ca_key, EVP_sha256()) <= 0) pki::Fail("signing the revocation list failed");
  Owned<BIO> out(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_X509_CRL(out.get(), crl.get()) != 1) pki::Fail("writing the revocation list failed");
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace riderless::security::revocation
