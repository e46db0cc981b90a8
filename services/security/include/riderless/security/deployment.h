#pragma once

/// @file
/// A DDS Security deployment directory, as `riderless security init` writes it and every
/// process checks it at start:
///
///     DIR/identity_ca.pem            the CA that issues identities (public)
///     DIR/permissions_ca.pem         the CA that signs governance and permissions (public)
///     DIR/governance.p7s             the domain's rules, signed by the permissions CA
///     DIR/<identity>/<vendor>/cert.pem, key.pem, permissions.p7s
///     DIR/ca-keys/*.key.pem          the two CAs' private keys: keep them off the hosts
///
/// Every identity (plant, controller, ...) has one certificate per vendor (cyclonedds,
/// fastdds), because the vendor decides how the subject name must hash: DDS Security derives
/// the participant GUID from a hash of the subject, the lower GUID starts the authentication
/// handshake, and Cyclone DDS 0.10.2 cannot parse the handshake request of Fast DDS 2.9.1.
/// So every Cyclone DDS certificate's subject hashes below every Fast DDS one (first hash bit
/// 0 versus 1): in any mixed pair Cyclone DDS starts, and every pairing works.
///
/// Nothing here includes a vendor header; bus/ turns the checked files into each
/// vendor's properties.

#include <cstdint>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace riderless::security {

/// A file of a deployment that is missing, expired, tampered with or does not match: the
/// message is one line, "<file>: <fault>". A user error (std::invalid_argument, exit code 2).
class SecurityError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The vendors, as the bus names them ("cyclonedds", "fastdds").
inline constexpr std::string_view kCycloneDds = "cyclonedds";
inline constexpr std::string_view kFastDds = "fastdds";

/// The handshake tier a vendor's certificates must hash into (0 sorts first). Cyclone DDS
/// first: it is the side whose handshake request the other vendor can parse.
int HandshakeTierOf(std::string_view vendor);

/// `t` as UTC text in a strftime `format` (the one formatter of times here: messages,
/// permissions validity, `security check`).
std::string UtcTime(std::time_t t, const char* format = "%Y-%m-%dT%H:%M:%SZ");

/// What a participant hands its vendor's security plugins: absolute paths.
struct IdentityFiles {
  std::string identity_ca;
  std::string certificate;
  std::string private_key;
  std::string permissions_ca;
  std::string governance;
  std::string permissions;
  /// The identity CA's revocation list (DIR/identity_crl.pem, made by `riderless security
  /// revoke`), or "" when the directory has none.
  std::string crl;
  /// The partitions its permissions allow (Grant::partitions; empty: the default only). Set
  /// by CheckIdentity.
  std::vector<std::string> partitions;
};

/// Where `identity`'s files for `vendor` are in `directory` (made absolute); nothing checked.
IdentityFiles FilesOf(const std::string& directory, std::string_view identity,
                      std::string_view vendor);

struct CheckOptions {
  std::int32_t domain_id = 0;
  std::time_t now = std::time(nullptr);
  /// Only for measuring the upstream limit: accept a certificate whose subject hashes into
  /// the other vendor's tier (a mixed pair with it fails authentication).
  bool allow_any_handshake_tier = false;
};

/// Checks, with OpenSSL, everything the vendors' plugins check and more, so that a bad file
/// stops the process with its name and the fault instead of a vague plugin failure: every
/// file present; the two CAs valid now and self-signed; the certificate issued by the identity
/// CA and valid now; the key belonging to it; governance and permissions signed by the
/// permissions CA; the permissions granting this certificate's subject, valid now, on this
/// domain; governance covering the domain; the subject in the vendor's handshake tier.
/// Throws SecurityError.
IdentityFiles CheckIdentity(const std::string& directory, std::string_view identity,
                            std::string_view vendor, const CheckOptions& options = {});

/// What one permissions grant allows.
struct Grant {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  /// The DDS partitions it allows both in (issue 28: a fleet's bicycle's own, or the fleet's
  /// pattern); names or patterns of * and ?. Empty: no <partitions> element, which both
  /// vendors read as the default partition only (the form before fleets).
  std::vector<std::string> partitions;
};

/// One identity certificate of a directory, as `riderless security check` shows it.
struct IdentityReport {
  std::string identity;
  std::string vendor;
  std::string subject;
  std::time_t not_after = 0;
  Grant grant;
  std::string fault;  ///< empty: CheckIdentity passes (on domain 0, now)
};

/// Every identity found in `directory`, each checked. Throws SecurityError if `directory`
/// is not a deployment at all (no CAs).
std::vector<IdentityReport> DescribeDirectory(const std::string& directory);

/// One identity to create, with what it may publish and subscribe.
struct RoleSpec {
  std::string identity;
  Grant grant;
  /// The bicycle in its subject's name; 0: InitOptions::bicycle_id.
  std::uint32_t bicycle_id = 0;
};

struct InitOptions {
  std::string directory;
  std::uint32_t bicycle_id = 1;
  std::vector<RoleSpec> roles;
  /// Certificates and permissions are valid from `not_before` (default: an hour ago, for
  /// clocks a little apart) for `days` days.
  int days = 365;
  std::optional<std::time_t> not_before;
  /// DDS domains the governance and permissions cover. Cyclone DDS 0.10's access-control
  /// parser refuses domain ids above 230 in these files (the RTPS port mapping allows 232),
  /// so a secure deployment lives on domains 0..230.
  std::int32_t domain_min = 0;
  std::int32_t domain_max = 230;
};

/// Writes a new deployment into `directory` (created; must not already hold one).
void InitDirectory(const InitOptions& options);

/// Fail closed: throws SecurityError when security is `required` (--require-security,
/// RIDERLESS_REQUIRE_SECURITY=1) and `directory` is empty, saying what to pass instead.
void RefusePlainIfRequired(bool required, const std::string& directory);

/// Revokes `identity` in the deployment `directory` (which holds ca-keys/): adds its
/// certificates for both vendors to DIR/identity_crl.pem, signed by the identity CA and valid
/// until the CA expires. Returns the serials revoked now. Processes read the list at start:
/// a revoked one refuses to start, and every other refuses it as a peer.
std::vector<std::string> RevokeIdentity(const std::string& directory, const std::string& identity);

/// Writes into `out` (new, or empty and this user's only) what a host running `identities`
/// needs of the deployment in `directory`: the two CA certificates, the governance, and those
/// identities' certificates, keys and permissions for both vendors. Never the CAs' keys or
/// another identity's files, so that a lost host gives away only what it ran as. Throws
/// SecurityError for a directory that is no deployment or an identity it does not hold.
void BundleIdentities(const std::string& directory, const std::vector<std::string>& identities,
                      const std::string& out);

}  // namespace riderless::security
