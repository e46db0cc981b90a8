#pragma once

// Private to security/: the identity CA's certificate revocation list (X.509 CRL, RFC 5280),
// DIR/identity_crl.pem. `riderless security revoke` writes it; the start-up check refuses a
// revoked certificate of the process's own; both vendors are handed it and refuse a revoked
// peer at the handshake (Cyclone DDS: org.eclipse.cyclonedds.sec.auth.crl; Fast DDS:
// dds.sec.auth.builtin.PKI-DH.identity_crl).

#include <ctime>
#include <string>
#include <vector>

#include "pki.h"

namespace riderless::security::revocation {

inline constexpr const char* kFileName = "identity_crl.pem";

/// The serial number of `cert`, in hexadecimal.
std::string SerialOf(X509* cert);

/// The serials the list at `path` revokes, after checking it is signed by `ca` and current at
/// `now`. Throws SecurityError naming `path` otherwise.
std::vector<std::string> ReadRevoked(const std::string& path, X509* ca, std::time_t now);

/// A PEM CRL revoking `serials`, signed by `ca` with `ca_key`, issued `now`, next update `next`.
std::string MakeList(X509* ca, EVP_PKEY* ca_key, const std::vector<std::string>& serials,
                     std::time_t now, std::time_t next);

}  // namespace riderless::security::revocation
