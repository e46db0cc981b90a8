#include "pki.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/bio.h>
#include <openssl/crypto.h>
#include <openssl/ec.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/rand.h>
#include <openssl/sha.h>
#include <openssl/x509v3.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "riderless/security/deployment.h"

namespace riderless::security::pki {
namespace {

struct BioFree {
  void operator()(BIO* p) const { BIO_free(p); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
struct Pkcs7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
struct StoreFree {
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
};
struct StoreCtxFree {
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
};

void AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr || X509_add_ext(cert, ext, -1) != 1) {
    X509_EXTENSION_free(ext);
    Fail("adding a certificate extension failed");
  }
  X509_EXTENSION_free(ext);
}

}  // namespace

[[noreturn]] void Fail(const std::string& what) {
  const std::string why = LastError();
  throw SecurityError(why.empty() ? what : what + " (" + why + ")");
}

std::string ReadFileOrThrow(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SecurityError(path + ": missing or unreadable");
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes) {
    throw SecurityError(path + ": over " + std::to_string(kMaxFileBytes) +
                        " bytes, more than any certificate, key, signed document or revocation "
                        "list of a deployment; not read");
  }
  return text;
}

void InitOpenSsl() {
  static const bool done = OPENSSL_init_crypto(OPENSSL_INIT_NO_ATEXIT, nullptr) == 1;
  (void)done;
}

std::string LastError() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    out = buf;  // the last one is the outermost reason
  }
  return out;
}

Key NewKey() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) Fail("generating a P-256 key failed");
  return key;
}

Name MakeName(const std::vector<std::pair<std::string, std::string>>& rdns) {
  Name name(X509_NAME_new());
  for (const auto& [attr, value] : rdns) {
    if (X509_NAME_add_entry_by_txt(name.get(), attr.c_str(), MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value.c_str()), -1, -1,
                                   0) != 1) {
      Fail("bad name attribute " + attr + "=" + value);
    }
  }
  return name;
}

std::string NameString(const X509_NAME* name) {
  std::string out;
  // RFC 2253 order: the last RDN first, as OpenSSL prints it and as Fast DDS compares it
  // (element by element, in order) with the permissions' <subject_name>.
  for (int i = X509_NAME_entry_count(name) - 1; i >= 0; --i) {
    const X509_NAME_ENTRY* e = X509_NAME_get_entry(name, i);
    const int nid = OBJ_obj2nid(X509_NAME_ENTRY_get_object(e));
    unsigned char* utf8 = nullptr;
    const int n = ASN1_STRING_to_UTF8(&utf8, X509_NAME_ENTRY_get_data(e));
    if (n < 0) continue;
    if (!out.empty()) out += ',';
    out += nid == NID_undef ? "?" : OBJ_nid2sn(nid);
    out += '=';
    out.append(reinterpret_cast<char*>(utf8), static_cast<std::size_t>(n));
    OPENSSL_free(utf8);
  }
  return out;
}

std::vector<unsigned char> NameHash(const X509_NAME* name) {
  unsigned char* der = nullptr;
  const int n = i2d_X509_NAME(name, &der);
  if (n <= 0) Fail("encoding a name failed");
  std::vector<unsigned char> md(SHA256_DIGEST_LENGTH);
  SHA256(der, static_cast<std::size_t>(n), md.data());
  OPENSSL_free(der);
  return md;
}

Certificate IssueCertificate(const X509_NAME* subject, EVP_PKEY* key, const X509_NAME* issuer_name,
                             EVP_PKEY* issuer_key, const Validity& validity, bool ca) {
  Certificate cert(X509_new());
  X509_set_version(cert.get(), 2);  // v3
  unsigned char serial[16];
  RAND_bytes(serial, sizeof serial);
  serial[0] &= 0x7f;  // positive
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert.get()));
  BN_free(bn);
  ASN1_TIME_set(X509_getm_notBefore(cert.get()), validity.not_before);
  ASN1_TIME_set(X509_getm_notAfter(cert.get()), validity.not_after);
  X509_set_subject_name(cert.get(), const_cast<X509_NAME*>(subject));
  X509_set_issuer_name(cert.get(), const_cast<X509_NAME*>(issuer_name));
  X509_set_pubkey(cert.get(), key);
  // The issuer certificate is only needed for the authority key id; for a CA it is itself.
  X509* issuer = ca ? cert.get() : nullptr;
  AddExtension(cert.get(), issuer, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE");
  AddExtension(cert.get(), issuer, NID_key_usage,
               ca ? "critical,keyCertSign,cRLSign,digitalSignature"
                  : "critical,digitalSignature,keyAgreement");
  AddExtension(cert.get(), issuer, NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), issuer_key, EVP_sha256()) <= 0) Fail("signing a certificate failed");
  return cert;
}

FILE* CreateExclusive(const std::string& path, mode_t mode) {
  // A new file or none: never one already there (another user's, to be read later) and never
  // through a symbolic link; created with its final mode before a byte is in it.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd < 0) {
    throw SecurityError(path + ": cannot be created (" + std::strerror(errno) +
                        "); security files are only ever written as new files");
  }
  ::fchmod(fd, mode);
  FILE* f = ::fdopen(fd, "w");
  if (f == nullptr) {
    ::close(fd);
    throw SecurityError(path + ": cannot be written");
  }
  return f;
}

void WriteNewFile(const std::string& path, const std::string& text, mode_t mode) {
  FILE* f = CreateExclusive(path, mode);
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw SecurityError(path + ": cannot be written");
}

void WritePem(const std::string& path, X509* cert) {
  FILE* f = CreateExclusive(path, 0644);
  const bool ok = PEM_write_X509(f, cert) == 1;
  if (std::fclose(f) != 0 || !ok) Fail(path + ": cannot be written");
}

void WritePem(const std::string& path, EVP_PKEY* key) {
  FILE* f = CreateExclusive(path, 0600);
  const bool ok = PEM_write_PrivateKey(f, key, nullptr, nullptr, 0, nullptr, nullptr) == 1;
  if (std::fclose(f) != 0 || !ok) Fail(path + ": cannot be written");
}

Certificate ReadCertificate(const std::string& path) {
  const std::string pem = ReadFileOrThrow(path);
  Bio in(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Certificate cert(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!cert) {
    LastError();
    throw SecurityError(path + ": not a PEM X.509 certificate");
  }
  return cert;
}

Key ReadKey(const std::string& path) {
  const std::string pem = ReadFileOrThrow(path);
  Bio in(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Key key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!key) {
    LastError();
    throw SecurityError(path + ": not an unencrypted PEM private key");
  }
  return key;
}

Validity ValidityOf(const X509* cert) {
  auto to_time = [](const ASN1_TIME* t) {
    tm parts{};
    ASN1_TIME_to_tm(t, &parts);
    return timegm(&parts);
  };
  return {to_time(X509_get0_notBefore(cert)), to_time(X509_get0_notAfter(cert))};
}

std::string IsoTime(std::time_t t) { return UtcTime(t); }

std::string VerifyIssuedBy(X509* cert, X509* ca, std::time_t now) {
  std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  std::unique_ptr<X509_STORE_CTX, StoreCtxFree> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  X509_STORE_CTX_set_time(ctx.get(), 0, now);
  if (X509_verify_cert(ctx.get()) == 1) return "";
  const std::string why = X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
  LastError();
  return why;
}

std::string SignSmime(std::string_view document, X509* signer, EVP_PKEY* key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  std::unique_ptr<PKCS7, Pkcs7Free> p7(PKCS7_sign(signer, key, nullptr, in.get(), flags));
  if (!p7) Fail("S/MIME signing failed");
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) Fail("S/MIME writing failed");
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string VerifySmime(const std::string& path, X509* ca) {
  const std::string smime = ReadFileOrThrow(path);
  Bio in(BIO_new_mem_buf(smime.data(), static_cast<int>(smime.size())));
  BIO* content = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7 || content == nullptr) {
    LastError();
    throw SecurityError(path + ": not a signed S/MIME document (multipart/signed)");
  }
  std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    const std::string why = LastError();
    throw SecurityError(path + ": signature does not verify against the permissions CA "
                        "(the document was changed after signing, or another CA signed it)" +
                        (why.empty() ? "" : ": " + why));
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace riderless::security::pki
