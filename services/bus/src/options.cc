#include "riderless/bus/options.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

#include "backends.h"
#include "riderless/security/deployment.h"

namespace riderless::bus {

std::string_view ToString(Middleware m) {
  switch (m) {
    case Middleware::kFastDds:
      return "fastdds";
    case Middleware::kCycloneDds:
      return "cyclonedds";
  }
  return "?";
}

Middleware ParseMiddleware(std::string_view name) {
  if (name == "fastdds" || name == "fast") return Middleware::kFastDds;
  if (name == "cyclonedds" || name == "cyclone") return Middleware::kCycloneDds;
  throw std::invalid_argument("unknown middleware '" + std::string(name) +
                              "': expected 'fastdds' or 'cyclonedds'");
}

Middleware DefaultMiddleware() {
  const char* env = std::getenv("RIDERLESS_MIDDLEWARE");
  if (env == nullptr || *env == '\0') return Middleware::kCycloneDds;
  try {
    return ParseMiddleware(env);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("RIDERLESS_MIDDLEWARE: ") + e.what());
  }
}

namespace {

bool IsIpv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

// Whether `address` is assigned to an interface of this host that is up and running.
bool IsLocalRunningAddress(const std::string& address) {
  in_addr want{};
  inet_pton(AF_INET, address.c_str(), &want);
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return true;  // cannot tell: let the vendor decide
  bool found = false;
  for (ifaddrs* i = list; i != nullptr && !found; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    const auto* sin = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    found = sin->sin_addr.s_addr == want.s_addr && (i->ifa_flags & IFF_UP) != 0 &&
            (i->ifa_flags & IFF_RUNNING) != 0;
  }
  freeifaddrs(list);
  return found;
}

}  // namespace


void Validate(const BusOptions& o) {
  if (o.domain_id < 0 || o.domain_id > kMaxDomainId) {
    throw std::invalid_argument("domain id " + std::to_string(o.domain_id) +
                                " out of range: expected 0.." + std::to_string(kMaxDomainId));
  }
  if (o.max_participant_index < 0 || o.max_participant_index > kMaxParticipantIndex) {
    throw std::invalid_argument("max participant index " +
                                std::to_string(o.max_participant_index) +
                                " out of range: expected 0.." + std::to_string(kMaxParticipantIndex));
  }
  // Domain 232 has room for indices 0..62 only (a larger one wrapped past 65535 into
  // another's ports).
  const std::int32_t highest = std::max({o.max_participant_index, o.participant_index,
                                         o.peer_indices.empty() ? 0 : *std::max_element(o.peer_indices.begin(), o.peer_indices.end())});
  if (highest >= 0 && highest <= kMaxParticipantIndex && !HasRtpsPorts(o.domain_id, highest)) {
    throw std::invalid_argument("participant index " + std::to_string(highest) + " on domain " +
                                std::to_string(o.domain_id) + " has no RTPS port (past 65535): " +
                                "lower --max-participants or use a lower domain");
  }
  const auto index_in_range = [](std::int32_t i) { return i >= 0 && i <= kMaxParticipantIndex; };
  if (o.participant_index != -1 && !index_in_range(o.participant_index)) {
    throw std::invalid_argument("participant index " + std::to_string(o.participant_index) +
                                " out of range: expected 0.." + std::to_string(kMaxParticipantIndex));
  }
  for (const std::int32_t i : o.peer_indices) {
    if (!index_in_range(i)) {
      throw std::invalid_argument("peer participant index " + std::to_string(i) +
                                  " out of range: expected 0.." + std::to_string(kMaxParticipantIndex));
    }
  }
  if (o.network == Network::kConfigured) {
    if (!IsIpv4(o.interface_address)) {
      throw std::invalid_argument("interface address '" + o.interface_address +
                                  "' is not an IPv4 address (e.g. 127.0.0.1)");
    }
    if (!IsLocalRunningAddress(o.interface_address)) {
      throw std::invalid_argument("interface address " + o.interface_address +
                                  " is not on an interface of this host that is up and "
                                  "running (see `ip addr`); --interface takes one of its own");
    }
    if (o.peers.empty()) {
      throw std::invalid_argument("no discovery peers: give at least one IPv4 address");
    }
    for (const auto& p : o.peers) {
      if (!IsIpv4(p)) {
        throw std::invalid_argument("peer '" + p + "' is not an IPv4 address");
      }
    }
  }
}

namespace internal {
std::optional<security::IdentityFiles> CheckedSecurityFiles(const BusOptions& o) {
  if (o.security.directory.empty()) return std::nullopt;
  security::CheckOptions check;
  check.domain_id = o.domain_id;
  check.allow_any_handshake_tier = o.security.allow_any_handshake_tier;
  security::IdentityFiles f = security::CheckIdentity(o.security.directory, o.security.identity,
                                                      ToString(o.middleware), check);
  // Both vendors read permissions without <partitions> as the default partition only, and
  // refuse an endpoint outside what they name (docs/fleet.md): the mode and the permissions
  // must agree, or every endpoint would be refused, each vendor in its own words.
  std::string granted;
  for (const auto& p : f.partitions) granted += (granted.empty() ? "" : ", ") + p;
  if (o.partitions == Partitions::kPerBicycle && f.partitions.empty()) {
    throw security::SecurityError(
        f.permissions + ": its permissions name no partitions (a directory for one bicycle), "
        "and --partitions bicycle puts every endpoint in its bicycle's: make the directory with "
        "`riderless security init DIR --bicycles N`, or run with --partitions default");
  }
  if (o.partitions == Partitions::kDefault && !f.partitions.empty()) {
    throw security::SecurityError(
        f.permissions + ": its permissions allow only the partitions " + granted +
        " (a fleet's directory, `security init --bicycles`), and --partitions default uses the "
        "default partition: run with --partitions bicycle");
  }
  return f;
}
}  // namespace internal

void CheckSecurity(const BusOptions& o) {
  security::RefusePlainIfRequired(o.security.required, o.security.directory);
  internal::CheckedSecurityFiles(o);
}

void AddBusOptions(CLI::App& app, BusOptions& options, std::string_view identity) {
  options.middleware = DefaultMiddleware();
  options.security.identity = std::string(identity);
  auto* mw = app.add_option_function<std::string>(
      "--middleware",
      [&options](const std::string& v) { options.middleware = ParseMiddleware(v); },
      "DDS vendor: fastdds | cyclonedds (default: $RIDERLESS_MIDDLEWARE, else cyclonedds)");
  mw->check(CLI::IsMember({"fastdds", "cyclonedds", "fast", "cyclone"}));
  mw->group("Bus");
  app.add_option("--domain", options.domain_id, "DDS domain id (default: $RIDERLESS_DOMAIN, else 0)")
      ->envname("RIDERLESS_DOMAIN")
      ->check(CLI::Range(0, kMaxDomainId))
      ->group("Bus");
  app.add_option_function<std::string>(
         "--network",
         [&options](const std::string& v) {
           options.network = v == "vendor" ? Network::kVendor : Network::kConfigured;
         },
         "configured: bind --interface, unicast discovery to --peers, no multicast (default); "
         "vendor: the vendor's own XML configuration (CYCLONEDDS_URI, Fast DDS profiles)")
      ->check(CLI::IsMember({"configured", "vendor"}))
      ->group("Bus");
  app.add_option("--interface", options.interface_address,
                 "local IPv4 address DDS binds to (default 127.0.0.1: this machine only)")
      ->group("Bus");
  app.add_option("--peers", options.peers,
                 "IPv4 addresses of the hosts to discover (default 127.0.0.1)")
      ->delimiter(',')
      ->group("Bus");
  app.add_option("--max-participants", options.max_participant_index,
                 "highest participant index probed per peer (default 15)")
      ->check(CLI::Range(0, kMaxParticipantIndex))
      ->group("Bus");
  app.add_option("--participant-index", options.participant_index,
                 "this participant's index, its two unicast ports (default: the lowest free)")
      ->check(CLI::Range(0, kMaxParticipantIndex))
      ->group("Bus");
  app.add_option("--peer-indices", options.peer_indices,
                 "discover only these participant indices on each peer (default: every one up "
                 "to --max-participants); `riderless run --bicycles` sets them")
      ->delimiter(',')
      ->check(CLI::Range(0, kMaxParticipantIndex))
      ->group("Bus");
  app.add_option_function<std::string>(
         "--partitions",
         [&options](const std::string& v) {
           options.partitions = v == "bicycle" ? Partitions::kPerBicycle : Partitions::kDefault;
         },
         "default: every endpoint in the DDS default partition (as before, and stock tools); "
         "bicycle: each in riderless/bicycle/<id>, readers of all bicycles in "
         "riderless/bicycle/* (a fleet; every process of the domain must say the same) "
         "(default: $RIDERLESS_PARTITIONS, else default)")
      ->envname("RIDERLESS_PARTITIONS")
      ->check(CLI::IsMember({"default", "bicycle"}))
      ->group("Bus");
  app.add_option("--security", options.security.directory,
                 "DDS Security: a directory made by `riderless security init` (default: "
                 "$RIDERLESS_SECURITY, else plain DDS)")
      ->envname("RIDERLESS_SECURITY")
      ->group("Bus");
  app.add_flag("--require-security", options.security.required,
               "refuse to start without --security (fail closed; default: "
               "$RIDERLESS_REQUIRE_SECURITY=1)")
      ->envname("RIDERLESS_REQUIRE_SECURITY")
      ->group("Bus");
  app.add_option("--identity", options.security.identity,
                 "with --security: which identity of the directory this process is")
      ->capture_default_str()
      ->group("Bus");
  // Up front, with the option errors: a bad file is the user's to fix, and the vendors' own
  // failures later would be vague (or, for some faults, none at all).
  app.parse_complete_callback([&options] {
    const bool missing = options.security.required && options.security.directory.empty();
    try {
      CheckSecurity(options);
    } catch (const security::SecurityError& e) {
      throw CLI::ValidationError(std::string(missing ? "--require-security: " : "--security: ") +
                                 e.what());
    }
  });
}

}  // namespace riderless::bus
