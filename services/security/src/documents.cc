#include "documents.h"

#include <algorithm>
#include <charconv>
#include <ctime>
#include <sstream>

namespace riderless::security::documents {
namespace {

constexpr std::string_view kHeader = R"(<?xml version="1.0" encoding="UTF-8"?>
)";

// DDS Security's validity format: xs:dateTime, written in UTC with its "Z". Cyclone DDS 0.10
// honours the zone (DDS_Security_parse_xml_date); Fast DDS 2.9 reads only the fields
// (std::get_time "%Y-%m-%dT%T", the zone ignored) and takes them as local time
// (std::mktime, PermissionsParser::parse_validity), so the same document is valid from a
// different instant in each time zone: see kZoneSlack.
std::string IsoUtc(std::time_t t) { return UtcTime(t, "%Y-%m-%dT%H:%M:%SZ"); }

// The instant `s` names: its fields in UTC, or at the offset it states (Z, +hh:mm, -hh:mm);
// none stated is UTC, as the documents of earlier versions were written. With `as_fast_dds`,
// the instant Fast DDS 2.9 reads instead: the fields as local time, whatever the zone says.
std::optional<std::time_t> ParseIso(std::string_view s, bool as_fast_dds) {
  tm parts{};
  const std::string text(s);
  const char* end = strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &parts);
  if (end == nullptr) return std::nullopt;
  if (as_fast_dds) {
    parts.tm_isdst = 0;  // as Fast DDS's memset leaves it: standard time, even in summer
    return std::mktime(&parts);
  }
  const std::string_view zone(end);
  long offset = 0;
  if (zone.size() == 6 && (zone[0] == '+' || zone[0] == '-') && zone[3] == ':') {
    int h = 0, m = 0;
    if (std::from_chars(zone.data() + 1, zone.data() + 3, h).ec != std::errc{} ||
        std::from_chars(zone.data() + 4, zone.data() + 6, m).ec != std::errc{}) {
      return std::nullopt;
    }
    offset = (zone[0] == '+' ? 1 : -1) * (h * 3600L + m * 60L);
  } else if (!zone.empty() && zone != "Z") {
    return std::nullopt;
  }
  return timegm(&parts) - offset;
}

void Domains(std::ostringstream& x, const DomainRange& d, const char* indent) {
  x << indent << "<domains><id_range><min>" << d.min << "</min><max>" << d.max
    << "</max></id_range></domains>\n";
}

// The text of each <tag>…</tag> inside `xml`, in order. The documents are ours and signed;
// this still never reads past the end, whatever the bytes.
std::vector<std::string_view> Elements(std::string_view xml, std::string_view tag) {
  std::vector<std::string_view> out;
  const std::string open = "<" + std::string(tag) + ">";
  const std::string close = "</" + std::string(tag) + ">";
  for (std::size_t at = 0;;) {
    const auto b = xml.find(open, at);
    if (b == std::string_view::npos) break;
    const auto e = xml.find(close, b + open.size());
    if (e == std::string_view::npos) break;
    out.push_back(xml.substr(b + open.size(), e - b - open.size()));
    at = e + close.size();
  }
  return out;
}

std::optional<std::string_view> First(std::string_view xml, std::string_view tag) {
  auto all = Elements(xml, tag);
  if (all.empty()) return std::nullopt;
  return all.front();
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\n' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\n' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<DomainRange> RangesIn(std::string_view xml) {
  std::vector<DomainRange> out;
  auto number = [](std::optional<std::string_view> s) -> std::optional<std::int32_t> {
    if (!s) return std::nullopt;
    const auto t = Trim(*s);
    std::int32_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
    return v;
  };
  for (auto domains : Elements(xml, "domains")) {
    for (auto range : Elements(domains, "id_range")) {
      auto lo = number(First(range, "min"));
      auto hi = number(First(range, "max"));
      if (lo && hi) out.push_back({*lo, *hi});
    }
    for (auto id : Elements(domains, "id")) {
      if (auto v = number(id)) out.push_back({*v, *v});
    }
  }
  return out;
}

// One topic rule. Payloads are not protected on their own (data_protection_kind NONE): the
// submessage that carries them is encrypted, and no relay or persistence service stands
// between writer and reader here, which is what the payload layer is for; a second AES-GCM
// over the same bytes bought nothing but time.
void TopicRule(std::ostringstream& x, const char* expression, const char* metadata) {
  x << "        <topic_rule>\n"
    << "          <topic_expression>" << expression << "</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>" << metadata << "</metadata_protection_kind>\n"
    << "          <data_protection_kind>NONE</data_protection_kind>\n"
       "        </topic_rule>\n";
}

}  // namespace

std::string GovernanceXml(const DomainRange& domains) {
  std::ostringstream x;
  x << kHeader
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n    <domain_rule>\n";
  Domains(x, domains, "      ");
  x << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
       "      <topic_access_rules>\n";
  // The loop's three topics with origin authentication: each reader also checks a MAC keyed
  // by a key only it and the writer share, so that a reader of a topic (the monitor reads
  // commands and states) holding the writer's submessage key cannot forge the writer to the
  // other readers. The first rule matching a topic applies, so these come before "*".
  // RTPS messages only signed (GMAC): their key is one per participant, shared with every
  // peer, so it authenticates no origin; it keeps outsiders from changing the INFO_TS and
  // INFO_DST beside the protected submessages. Fast DDS 2.9 readers do not require the
  // receiver-specific MAC (docs/security.md, "Origin authentication").
  for (const char* topic : {"riderless/command", "riderless/state", "riderless/gains"}) {
    TopicRule(x, topic, "ENCRYPT_WITH_ORIGIN_AUTHENTICATION");
  }
  TopicRule(x, "*", "ENCRYPT");
  x << "      </topic_access_rules>\n"
       "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

std::string PermissionsXml(std::string_view grant_name, std::string_view subject,
                           std::time_t not_before, std::time_t not_after,
                           const DomainRange& domains, const Grant& grant) {
  std::ostringstream x;
  x << kHeader
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n    <grant name=\"" << grant_name << "\">\n"
    << "      <subject_name>" << subject << "</subject_name>\n"
    << "      <validity>\n        <not_before>" << IsoUtc(not_before - kZoneSlack)
    << "</not_before>\n        <not_after>" << IsoUtc(not_after + kZoneSlack)
    << "</not_after>\n      </validity>\n      <allow_rule>\n";
  Domains(x, domains, "        ");
  for (const auto& [what, topics] :
       {std::pair{"publish", &grant.publish}, std::pair{"subscribe", &grant.subscribe}}) {
    if (topics->empty()) continue;
    x << "        <" << what << ">\n          <topics>\n";
    for (const auto& t : *topics) x << "            <topic>" << t << "</topic>\n";
    x << "          </topics>\n";
    if (!grant.partitions.empty()) {  // absent: the default partition only
      x << "          <partitions>\n";
      for (const auto& p : grant.partitions) x << "            <partition>" << p << "</partition>\n";
      x << "          </partitions>\n";
    }
    x << "        </" << what << ">\n";
  }
  x << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x.str();
}

PermissionsView ReadPermissions(std::string_view xml) {
  PermissionsView v;
  if (auto s = First(xml, "subject_name")) v.subject = std::string(Trim(*s));
  if (auto validity = First(xml, "validity")) {
    if (auto b = First(*validity, "not_before")) {
      v.not_before = ParseIso(Trim(*b), false);
      v.fast_dds_not_before = ParseIso(Trim(*b), true);
    }
    if (auto a = First(*validity, "not_after")) {
      v.not_after = ParseIso(Trim(*a), false);
      v.fast_dds_not_after = ParseIso(Trim(*a), true);
    }
  }
  for (auto rule : Elements(xml, "allow_rule")) {
    auto ranges = RangesIn(rule);
    v.domains.insert(v.domains.end(), ranges.begin(), ranges.end());
    // The partitions of every publish and subscribe block, each once (init writes the same
    // list in both).
    auto partitions = [&v](std::string_view block) {
      for (auto p : Elements(block, "partition")) {
        const std::string name(Trim(p));
        if (std::find(v.grant.partitions.begin(), v.grant.partitions.end(), name) ==
            v.grant.partitions.end()) {
          v.grant.partitions.push_back(name);
        }
      }
    };
    for (auto pub : Elements(rule, "publish")) {
      for (auto t : Elements(pub, "topic")) v.grant.publish.emplace_back(Trim(t));
      partitions(pub);
    }
    for (auto sub : Elements(rule, "subscribe")) {
      for (auto t : Elements(sub, "topic")) v.grant.subscribe.emplace_back(Trim(t));
      partitions(sub);
    }
  }
  return v;
}

std::vector<DomainRange> ReadGovernanceDomains(std::string_view xml) {
  std::vector<DomainRange> out;
  for (auto rule : Elements(xml, "domain_rule")) {
    auto ranges = RangesIn(rule);
    out.insert(out.end(), ranges.begin(), ranges.end());
  }
  return out;
}

bool Covers(const std::vector<DomainRange>& ranges, std::int32_t domain) {
  for (const auto& r : ranges) {
    if (domain >= r.min && domain <= r.max) return true;
  }
  return false;
}

}  // namespace riderless::security::documents
