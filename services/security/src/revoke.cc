// `riderless security revoke`: an identity taken out of a deployment, e.g. the controller of
// a lost host. Its certificates go on the identity CA's revocation list; the list replaces
// the old one in one rename, so a process starting meanwhile reads the old list or the new.

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "new_directory.h"
#include "pki.h"
#include "revocation.h"
#include "riderless/security/deployment.h"

namespace riderless::security {

std::vector<std::string> RevokeIdentity(const std::string& directory, const std::string& identity) {
  pki::InitOpenSsl();
  namespace fs = std::filesystem;
  const std::string dir = DeploymentWithIdentity(directory, identity);
  const std::string key_path = dir + "/ca-keys/identity_ca.key.pem";
  if (!fs::exists(key_path)) {
    throw SecurityError(key_path + ": missing: revoke where the deployment was made (its "
                        "ca-keys/), not on a host");
  }
  auto ca = pki::ReadCertificate(dir + "/identity_ca.pem");
  auto ca_key = pki::ReadKey(key_path);
  const std::time_t now = std::time(nullptr);
  const std::string list = dir + "/" + revocation::kFileName;
  std::vector<std::string> serials;
  if (fs::exists(list)) serials = revocation::ReadRevoked(list, ca.get(), now);
  std::vector<std::string> added;
  for (const std::string_view vendor : {kCycloneDds, kFastDds}) {
    auto cert = pki::ReadCertificate(dir + "/" + identity + "/" + std::string(vendor) + "/cert.pem");
    const std::string serial = revocation::SerialOf(cert.get());
    if (std::find(serials.begin(), serials.end(), serial) == serials.end()) {
      serials.push_back(serial);
      added.push_back(serial);
    }
  }
  // Issued an hour back, as the certificates are, for hosts whose clocks run a little behind.
  const std::string pem = revocation::MakeList(ca.get(), ca_key.get(), serials, now - 3600,
                                               pki::ValidityOf(ca.get()).not_after);
  const std::string fresh = list + ".new";
  std::remove(fresh.c_str());  // left by an interrupted revoke: ours, in our directory
  pki::WriteNewFile(fresh, pem, 0644);
  std::error_code ec;
  fs::rename(fresh, list, ec);
  if (ec) throw SecurityError(list + ": cannot be replaced (" + ec.message() + ")");
  return added;
}

}  // namespace riderless::security
