#include "security_properties.h"

namespace riderless::bus::internal {
namespace {

// Both vendors take file URIs; Fast DDS 2.9 only the three-slash form (docs/vendor-facts.md).
std::string Uri(const std::string& absolute_path) { return "file://" + absolute_path; }

}  // namespace

PropertyList FastDdsSecurityProperties(const security::IdentityFiles& f) {
  PropertyList p = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", Uri(f.identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", Uri(f.certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", Uri(f.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", Uri(f.permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", Uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", Uri(f.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  // The identity CA's revocation list (security revoke): a revoked peer fails the handshake.
  if (!f.crl.empty()) p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", Uri(f.crl));
  return p;
}

PropertyList CycloneDdsSecurityProperties(const security::IdentityFiles& f,
                                          const std::string& plugin_dir) {
  const std::string dir = plugin_dir.empty() ? "" : plugin_dir + "/";
  PropertyList p = {
      {"dds.sec.auth.library.path", dir + "libdds_security_auth.so"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", Uri(f.identity_ca)},
      {"dds.sec.auth.identity_certificate", Uri(f.certificate)},
      {"dds.sec.auth.private_key", Uri(f.private_key)},
      {"dds.sec.access.library.path", dir + "libdds_security_ac.so"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", Uri(f.permissions_ca)},
      {"dds.sec.access.governance", Uri(f.governance)},
      {"dds.sec.access.permissions", Uri(f.permissions)},
      {"dds.sec.crypto.library.path", dir + "libdds_security_crypto.so"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  if (!f.crl.empty()) p.emplace_back("org.eclipse.cyclonedds.sec.auth.crl", Uri(f.crl));
  return p;
}

}  // namespace riderless::bus::internal
