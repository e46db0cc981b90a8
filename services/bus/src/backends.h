#pragma once

// Private to bus/: the two vendor backends and what they share.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "riderless/bus/bus.h"
#include "riderless/bus/discovery.h"
#include "riderless/security/deployment.h"

namespace riderless::bus::internal {

// `security`: the checked files of options.security, or null for plain DDS.
std::unique_ptr<Participant> CreateFastDdsParticipant(const BusOptions& options,
                                                      const security::IdentityFiles* security);
std::unique_ptr<Participant> CreateCycloneDdsParticipant(const BusOptions& options,
                                                         const security::IdentityFiles* security);

// The RTPS ports (options.h) as sockets take them; Validate has refused indices without one.
inline std::uint16_t MetatrafficUnicastPort(std::int32_t domain, std::int32_t index) {
  return static_cast<std::uint16_t>(RtpsDiscoveryPort(domain, index));
}
inline std::uint16_t UserUnicastPort(std::int32_t domain, std::int32_t index) {
  return static_cast<std::uint16_t>(RtpsUserPort(domain, index));
}

// The lowest participant index >= `from` whose two unicast ports are free on `address`,
// or -1 if none up to `max_index`. Probed by binding, as the vendors themselves do.
std::int32_t FindFreeParticipantIndex(const std::string& address, std::int32_t domain,
                                      std::int32_t from, std::int32_t max_index);

// options.security checked for options.middleware (security::CheckIdentity); nullopt when
// plain. Throws security::SecurityError.
std::optional<security::IdentityFiles> CheckedSecurityFiles(const BusOptions& options);

// Cyclone reads a domain's configuration once per process: creates it on first use.
std::int32_t EnsureCycloneDomain(const BusOptions& options);
// A Cyclone participant entity (dds_entity_t) named for this process, secured with
// `security` when not null; the caller deletes it. Throws BusError.
std::int32_t CreateCycloneParticipantEntity(const BusOptions& options,
                                            const security::IdentityFiles* security);

// The name our participants carry in discovery: "<program>[<pid>]".
std::string ParticipantName();

DomainSnapshot DiscoverCyclone(const BusOptions& options, const security::IdentityFiles* security,
                               std::chrono::milliseconds listen);
DomainSnapshot DiscoverFastDds(const BusOptions& options, const security::IdentityFiles* security,
                               std::chrono::milliseconds listen);

// Cyclone reads a domain's configuration once per process: creates it on first use.
std::int32_t EnsureCycloneDomain(const BusOptions& options);
// A Cyclone participant entity (dds_entity_t) named for this process; the caller deletes it.
std::int32_t CreateCycloneParticipantEntity(const BusOptions& options);

// The name our participants carry in discovery: "<program>[<pid>]".
std::string ParticipantName();

DomainSnapshot DiscoverCyclone(const BusOptions& options, std::chrono::milliseconds listen);
DomainSnapshot DiscoverFastDds(const BusOptions& options, std::chrono::milliseconds listen);

}  // namespace riderless::bus::internal
