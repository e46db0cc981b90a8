// `riderless security init`: two CAs, the governance, and per identity and vendor a key, a
// certificate and signed permissions.


#include "documents.h"
#include "new_directory.h"
#include "pki.h"
#include "riderless/security/deployment.h"

namespace riderless::security {
namespace {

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
      auto subject = SubjectFor(role.identity, role.bicycle_id != 0 ? role.bicycle_id : o.bicycle_id, vendor);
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
