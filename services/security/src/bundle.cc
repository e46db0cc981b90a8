// `riderless security bundle`: what one host needs of a deployment, and nothing else. The
// directory `init` makes holds every identity's key; a host that holds them all can be any of
// them once it is lost. A bundle holds the two CA certificates, the governance and the
// named identities' own files: never the CAs' keys, never another identity's key.

#include <filesystem>
#include <fstream>
#include <sstream>

#include "new_directory.h"
#include "pki.h"
#include "revocation.h"
#include "riderless/security/deployment.h"

namespace riderless::security {
namespace {

void Copy(const std::string& from, const std::string& to, mode_t mode) {
  pki::WriteNewFile(to, pki::ReadFileOrThrow(from), mode);
}

}  // namespace

void BundleIdentities(const std::string& directory, const std::vector<std::string>& identities,
                      const std::string& out) {
  pki::InitOpenSsl();
  if (identities.empty()) throw SecurityError("a bundle needs at least one identity");
  std::string from;
  for (const auto& identity : identities) from = DeploymentWithIdentity(directory, identity);
  MakeDeploymentDirectory(out);
  for (const char* common : {"identity_ca.pem", "permissions_ca.pem", "governance.p7s"}) {
    Copy(from + "/" + common, out + "/" + common, 0644);
  }
  if (std::filesystem::exists(from + "/" + revocation::kFileName)) {
    Copy(from + "/" + revocation::kFileName, out + "/" + revocation::kFileName, 0644);
  }
  for (const auto& identity : identities) {
    MakeDirectory(out + "/" + identity, 0755);
    for (const std::string_view vendor : {kCycloneDds, kFastDds}) {
      const std::string v(vendor);
      const std::string src = from + "/" + identity + "/" + v, dst = out + "/" + identity + "/" + v;
      MakeDirectory(dst, 0700);
      Copy(src + "/cert.pem", dst + "/cert.pem", 0644);
      Copy(src + "/key.pem", dst + "/key.pem", 0600);
      Copy(src + "/permissions.p7s", dst + "/permissions.p7s", 0644);
    }
  }
}

}  // namespace riderless::security
