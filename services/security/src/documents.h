#pragma once

// Private to security/: the two DDS Security XML documents (OMG DDS Security 1.1, §9.4.1):
// the domain governance and one identity's permissions. Written here, and read back (after
// their signature is verified) only as far as the start-up checks and `security check` need.

#include <cstdint>
#include <ctime>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "riderless/security/deployment.h"

namespace riderless::security::documents {

struct DomainRange {
  std::int32_t min = 0;
  std::int32_t max = 0;
};

/// Discovery and liveliness encrypted, RTPS messages signed; the submessages of command,
/// state and gains encrypted with origin authentication, those of every other topic
/// encrypted; unauthenticated participants refused; read and write access control on every
/// topic.
std::string GovernanceXml(const DomainRange& domains);

/// How much wider a permissions document's validity is written than the certificate's, on
/// each side: a day, more than any time zone's offset from UTC (-12 h to +14 h). Fast DDS 2.9
/// reads the validity's date and time as local time, so a document valid from its
/// certificate's first second was, for a Fast DDS participant in UTC-8, not valid for another
/// 8 hours (and in UTC+9 expired 9 hours early). The certificates (X.509, in UTC to every
/// vendor) stay what bounds an identity's life; the permissions never do, in any zone.
inline constexpr std::time_t kZoneSlack = 86400;

/// A grant on `domains` to `subject`, valid from `not_before` - kZoneSlack to `not_after` +
/// kZoneSlack (pass the certificate's validity).
std::string PermissionsXml(std::string_view grant_name, std::string_view subject,
                           std::time_t not_before, std::time_t not_after,
                           const DomainRange& domains, const Grant& grant);

/// What the checks read back from a verified document; nullopt where it is missing.
struct PermissionsView {
  std::optional<std::string> subject;
  std::optional<std::time_t> not_before, not_after;
  /// The same two as Fast DDS 2.9 reads them in this process's time zone (see kZoneSlack).
  std::optional<std::time_t> fast_dds_not_before, fast_dds_not_after;
  std::vector<DomainRange> domains;
  Grant grant;
};
PermissionsView ReadPermissions(std::string_view xml);
/// The domain ranges of every domain rule.
std::vector<DomainRange> ReadGovernanceDomains(std::string_view xml);

bool Covers(const std::vector<DomainRange>& ranges, std::int32_t domain);

}  // namespace riderless::security::documents
