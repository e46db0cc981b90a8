#include "riderless/security/deployment.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <climits>
#include <cstdlib>

#include "documents.h"
#include "pki.h"
#include "revocation.h"

namespace riderless::security {
namespace {

std::string Absolute(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  throw SecurityError(path + ": no such directory (make one with `riderless security init " +
                      path + "`)");
}

bool IsDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::vector<std::string> Subdirectories(const std::string& path) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(path.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != ".." && name != "ca-keys" && IsDirectory(path + "/" + name)) {
        out.push_back(name);
      }
    }
    ::closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A CA certificate usable now: self-signed and within its validity.
pki::Certificate CheckCa(const std::string& path, std::time_t now) {
  auto ca = pki::ReadCertificate(path);
  const auto v = pki::ValidityOf(ca.get());
  if (now > v.not_after) throw SecurityError(path + ": CA certificate expired on " + pki::IsoTime(v.not_after));
  if (now < v.not_before) {
    throw SecurityError(path + ": CA certificate not valid before " + pki::IsoTime(v.not_before));
  }
  if (const auto why = pki::VerifyIssuedBy(ca.get(), ca.get(), now); !why.empty()) {
    throw SecurityError(path + ": not a usable self-signed CA certificate (" + why + ")");
  }
  return ca;
}

// Fast DDS 2.9 reads the validity in local time (documents.h, kZoneSlack): a directory made
// without the slack (by an earlier version) passes the UTC check above and is still refused
// by Fast DDS in a zone west of UTC. Say so here, with the zone, rather than let the vendor
// refuse "the files" without a reason.
void CheckFastDdsReading(const std::string& path, const documents::PermissionsView& p,
                         std::time_t now) {
  const char* tz = std::getenv("TZ");
  const std::string zone = std::string("in this time zone (TZ=") + (tz ? tz : "unset") + ")";
  const std::string why =
      ": Fast DDS 2.9 reads the validity's date as local time, ignoring its zone; make the "
      "directory again with this version's `riderless security init`, which writes a day's "
      "margin on each side";
  if (p.fast_dds_not_before && now < *p.fast_dds_not_before) {
    throw SecurityError(path + ": permissions not valid before " + pki::IsoTime(*p.fast_dds_not_before) +
                        " for Fast DDS " + zone + why);
  }
  if (p.fast_dds_not_after && now > *p.fast_dds_not_after) {
    throw SecurityError(path + ": permissions expired on " + pki::IsoTime(*p.fast_dds_not_after) +
                        " for Fast DDS " + zone + why);
  }
}

std::string Ordinal(int tier) { return tier == 0 ? "first" : "second"; }

}  // namespace

std::string UtcTime(std::time_t t, const char* format) {
  tm parts{};
  gmtime_r(&t, &parts);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &parts);
  return buf;
}

int HandshakeTierOf(std::string_view vendor) { return vendor == kCycloneDds ? 0 : 1; }

IdentityFiles FilesOf(const std::string& directory, std::string_view identity,
                      std::string_view vendor) {
  const std::string dir = Absolute(directory);
  const std::string own = dir + "/" + std::string(identity) + "/" + std::string(vendor) + "/";
  const std::string crl = dir + "/" + revocation::kFileName;
  struct stat st {};
  return {dir + "/identity_ca.pem",    own + "cert.pem",         own + "key.pem",
          dir + "/permissions_ca.pem", dir + "/governance.p7s", own + "permissions.p7s",
          ::stat(crl.c_str(), &st) == 0 ? crl : "", {}};
}

IdentityFiles CheckIdentity(const std::string& directory, std::string_view identity,
                            std::string_view vendor, const CheckOptions& o) {
  pki::InitOpenSsl();
  const IdentityFiles f = FilesOf(directory, identity, vendor);
  if (!IsDirectory(directory + "/" + std::string(identity))) {
    std::string known;
    for (const auto& d : Subdirectories(directory)) known += (known.empty() ? "" : ", ") + d;
    throw SecurityError(directory + "/" + std::string(identity) + ": no identity '" +
                        std::string(identity) + "' in this directory (it has: " + known + ")");
  }
  auto identity_ca = CheckCa(f.identity_ca, o.now);
  auto permissions_ca = CheckCa(f.permissions_ca, o.now);

  auto cert = pki::ReadCertificate(f.certificate);
  const auto v = pki::ValidityOf(cert.get());
  if (o.now > v.not_after) throw SecurityError(f.certificate + ": certificate expired on " + pki::IsoTime(v.not_after));
  if (o.now < v.not_before) {
    throw SecurityError(f.certificate + ": certificate not valid before " + pki::IsoTime(v.not_before));
  }
  if (const auto why = pki::VerifyIssuedBy(cert.get(), identity_ca.get(), o.now); !why.empty()) {
    throw SecurityError(f.certificate + ": not issued by " + f.identity_ca + " (" + why + ")");
  }
  if (!f.crl.empty()) {
    const auto revoked = revocation::ReadRevoked(f.crl, identity_ca.get(), o.now);
    const std::string serial = revocation::SerialOf(cert.get());
    if (std::find(revoked.begin(), revoked.end(), serial) != revoked.end()) {
      throw SecurityError(f.certificate + ": revoked (serial " + serial + " is in " + f.crl +
                          "); this identity may not join: make the host a new bundle of "
                          "another identity, or a new deployment");
    }
  }
  auto key = pki::ReadKey(f.private_key);
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    pki::LastError();
    throw SecurityError(f.private_key + ": not the key of " + f.certificate);
  }
  const X509_NAME* subject_name = X509_get_subject_name(cert.get());
  const std::string subject = pki::NameString(subject_name);
  const int tier = (pki::NameHash(subject_name)[0] & 0x80) ? 1 : 0;
  if (!o.allow_any_handshake_tier && tier != HandshakeTierOf(vendor)) {
    throw SecurityError(f.certificate + ": subject " + subject + " sorts " + Ordinal(tier) +
                        " in the handshake order, where " + std::string(vendor) +
                        " certificates must sort " + Ordinal(HandshakeTierOf(vendor)) +
                        " (a Fast DDS 2.9 participant that starts the handshake with a Cyclone "
                        "DDS 0.10 one fails); use the certificate `riderless security init` made "
                        "for " + std::string(vendor));
  }

  const auto governance = pki::VerifySmime(f.governance, permissions_ca.get());
  if (!documents::Covers(documents::ReadGovernanceDomains(governance), o.domain_id)) {
    throw SecurityError(f.governance + ": no domain rule for domain " + std::to_string(o.domain_id));
  }
  const auto permissions = documents::ReadPermissions(pki::VerifySmime(f.permissions, permissions_ca.get()));
  if (!permissions.subject) throw SecurityError(f.permissions + ": no <subject_name>");
  if (*permissions.subject != subject) {
    throw SecurityError(f.permissions + ": grants " + *permissions.subject + ", but " +
                        f.certificate + " is " + subject + " (files of two identities mixed)");
  }
  if (!permissions.not_before || !permissions.not_after) {
    throw SecurityError(f.permissions + ": no readable <validity>");
  }
  if (o.now > *permissions.not_after) {
    throw SecurityError(f.permissions + ": permissions expired on " + pki::IsoTime(*permissions.not_after));
  }
  if (o.now < *permissions.not_before) {
    throw SecurityError(f.permissions + ": permissions not valid before " + pki::IsoTime(*permissions.not_before));
  }
  if (vendor == kFastDds) CheckFastDdsReading(f.permissions, permissions, o.now);
  if (!documents::Covers(permissions.domains, o.domain_id)) {
    throw SecurityError(f.permissions + ": grants nothing on domain " + std::to_string(o.domain_id));
  }
  IdentityFiles checked = f;
  checked.partitions = permissions.grant.partitions;
  return checked;
}

void RefusePlainIfRequired(bool required, const std::string& directory) {
  if (!required || !directory.empty()) return;
  throw SecurityError(
      "security is required (--require-security or RIDERLESS_REQUIRE_SECURITY=1) and no "
      "security files are given: pass --security DIR (or RIDERLESS_SECURITY=DIR), a directory "
      "made by `riderless security init`; nothing is started on plain DDS");
}

std::vector<IdentityReport> DescribeDirectory(const std::string& directory) {
  pki::InitOpenSsl();
  const std::string dir = Absolute(directory);
  pki::ReadCertificate(dir + "/identity_ca.pem");  // not a deployment at all: say so
  auto permissions_ca = pki::ReadCertificate(dir + "/permissions_ca.pem");
  std::vector<IdentityReport> out;
  for (const auto& identity : Subdirectories(dir)) {
    for (const auto& vendor : Subdirectories(dir + "/" + identity)) {
      IdentityReport r{identity, vendor, "", 0, {}, ""};
      try {
        const auto f = FilesOf(dir, identity, vendor);
        auto cert = pki::ReadCertificate(f.certificate);
        r.subject = pki::NameString(X509_get_subject_name(cert.get()));
        r.not_after = pki::ValidityOf(cert.get()).not_after;
        r.grant = documents::ReadPermissions(pki::VerifySmime(f.permissions, permissions_ca.get())).grant;
        CheckIdentity(dir, identity, vendor);
      } catch (const SecurityError& e) {
        r.fault = e.what();
      }
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace riderless::security
