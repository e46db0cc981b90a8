// `riderless security init`: two CAs, the governance, and per identity and vendor a key, a
// certificate and signed permissions.

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "documents.h"
#include "pki.h"
#include "riderless/security/deployment.h"

namespace riderless::security {
namespace {

// A directory made here, now: one that exists already (made by whom?) is refused.
void MakeDirectory(const std::string& path, mode_t mode) {
  if (::mkdir(path.c_str(), mode) != 0) {
    throw SecurityError(path + ": cannot create the directory (" + std::strerror(errno) + ")");
  }
  ::chmod(path.c_str(), mode);  // whatever the umask
}

// The deployment's own directory. Made here if it does not exist; if it does, only an empty
// directory (not a link) that this user owns and no one else may write to: in a shared
// folder such as /tmp another user could have made it first, and would read the CAs' keys.
void MakeDeploymentDirectory(const std::string& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) throw SecurityError(dir + ": " + std::strerror(errno));
    MakeDirectory(dir, 0755);
    return;
  }
  const std::string refuse = dir + ": refused: ";
  if (S_ISLNK(st.st_mode)) throw SecurityError(refuse + "a symbolic link; give the directory itself");
  if (!S_ISDIR(st.st_mode)) throw SecurityError(refuse + "not a directory");
  if (st.st_uid != ::geteuid()) {
    throw SecurityError(refuse + "owned by another user (uid " + std::to_string(st.st_uid) +
                        "), who could read the keys made in it; choose a directory of your own");
  }
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    throw SecurityError(refuse + "writable by others (mode " +
                        std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
                        std::to_string(st.st_mode & 7) + "); chmod go-w it or choose another");
  }
  if (std::filesystem::exists(dir + "/identity_ca.pem") ||
      std::filesystem::exists(dir + "/permissions_ca.pem")) {
    throw SecurityError(dir + ": already holds a deployment (remove it, or choose another directory)");
  }
  if (!std::filesystem::is_empty(dir)) {
    throw SecurityError(refuse + "not empty; `init` makes a deployment only in a new or empty directory");
  }
}

// The identity's subject: its role, bicycle and vendor, plus a counter where needed so that
// the name's hash falls in the vendor's handshake tier (half of all names do; see
// deployment.h). The counter is part of the name, not hidden: `security check` shows it.
pki::Name SubjectFor(const std::string& identity, std::uint32_t bicycle_id,
                     std::string_view vendor) {
  const std::string base =
      identity + ".bicycle" + std::to_string(bicycle_id) + "." + std::string(vendor);
  for (int n = 0; n < 1000; ++n) {
    const std::string cn = n == 0 ? base : base + "." + std::to_string(n);
    auto name = pki::MakeName({{"O", "riderless"}, {"CN", cn}});
    const int tier = (pki::NameHash(name.get())[0] & 0x80) ? 1 : 0;
    if (tier == HandshakeTierOf(vendor)) return name;
  }
  throw SecurityError("no subject name for " + base + " in its handshake tier");  // p = 2^-1000
}

}  // namespace

void InitDirectory(const InitOptions& o) {
  pki::InitOpenSsl();
  if (o.days < 1 || o.days > 36500) throw SecurityError("--days must be 1..36500");
  const std::string& dir = o.directory;
  MakeDeploymentDirectory(dir);
  const std::time_t from = o.not_before.value_or(std::time(nullptr) - 3600);
  const pki::Validity validity{from, from + static_cast<std::time_t>(o.days) * 86400};
  const documents::DomainRange domains{o.domain_min, o.domain_max};

  MakeDirectory(dir + "/ca-keys", 0700);
  auto make_ca = [&](const std::string& name, const std::string& file) {
    auto key = pki::NewKey();
    auto subject = pki::MakeName({{"O", "riderless"}, {"CN", name}});
    auto cert = pki::IssueCertificate(subject.get(), key.get(), subject.get(), key.get(), validity, true);
    pki::WritePem(dir + "/" + file + ".pem", cert.get());
    pki::WritePem(dir + "/ca-keys/" + file + ".key.pem", key.get());
    return std::pair{std::move(cert), std::move(key)};
  };
  auto [identity_ca, identity_ca_key] = make_ca("riderless identity CA", "identity_ca");
  auto [permissions_ca, permissions_ca_key] = make_ca("riderless permissions CA", "permissions_ca");

  pki::WriteNewFile(dir + "/governance.p7s",
                    pki::SignSmime(documents::GovernanceXml(domains), permissions_ca.get(),
                                   permissions_ca_key.get()),
                    0644);

  for (const auto& role : o.roles) {
    MakeDirectory(dir + "/" + role.identity, 0755);
    for (const std::string_view vendor : {kCycloneDds, kFastDds}) {
      const std::string own = dir + "/" + role.identity + "/" + std::string(vendor);
      MakeDirectory(own, 0700);
      auto key = pki::NewKey();
      auto subject = SubjectFor(role.identity, o.bicycle_id, vendor);
      auto cert = pki::IssueCertificate(subject.get(), key.get(),
                                        X509_get_subject_name(identity_ca.get()),
                                        identity_ca_key.get(), validity, false);
      pki::WritePem(own + "/cert.pem", cert.get());
      pki::WritePem(own + "/key.pem", key.get());
      const std::string xml = documents::PermissionsXml(
          role.identity, pki::NameString(subject.get()), validity.not_before,
          validity.not_after, domains, role.grant);
      pki::WriteNewFile(own + "/permissions.p7s",
                        pki::SignSmime(xml, permissions_ca.get(), permissions_ca_key.get()), 0644);
    }
  }
}

}  // namespace riderless::security
