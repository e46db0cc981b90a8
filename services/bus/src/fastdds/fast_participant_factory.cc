// The Fast DDS backend's participants: their network QoS (ours, or the vendor's XML), DDS
// Security on top, and the choice of a free participant index. Shared by the bus's
// participant (fast_participant.cc) and by discovery (fast_discovery.cc).

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <chrono>
#include <memory>
#include <string>

#include "../backends.h"
#include "../security_properties.h"
#include "fast_participant.h"

namespace riderless::bus::internal {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

// DDS Security on top of whatever network setup the QoS has.
dds::DomainParticipantQos Secured(dds::DomainParticipantQos qos,
                                  const security::IdentityFiles* security) {
  if (security == nullptr) return qos;
  for (auto& [name, value] : FastDdsSecurityProperties(*security)) {
    qos.properties().properties().emplace_back(name, value);
  }
  return qos;
}

}  // namespace

constexpr std::chrono::milliseconds kAnnouncementPeriod{250};

dds::DomainParticipantQos ConfiguredQos(const BusOptions& o, std::int32_t index) {
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  qos.name(ParticipantName());
  // UDPv4 on the chosen interface only: no shared memory (it would not cross to Cyclone or
  // into another network namespace), nothing on interfaces we were not given.
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back(o.interface_address);
  qos.transport().user_transports.push_back(udp);

  auto& wire = qos.wire_protocol();
  wire.participant_id = index;
  // An explicit metatraffic unicast locator replaces the default multicast one: no
  // multicast at all (Fast DDS docs, "Disabling multicast").
  rtps::Locator_t meta;
  rtps::IPLocator::setIPv4(meta, o.interface_address);
  meta.port = MetatrafficUnicastPort(o.domain_id, index);
  wire.builtin.metatrafficUnicastLocatorList.push_back(meta);
  rtps::Locator_t user;
  rtps::IPLocator::setIPv4(user, o.interface_address);
  user.port = UserUnicastPort(o.domain_id, index);
  wire.default_unicast_locator_list.push_back(user);
  // A participant that joins later is found only by the announcements of the ones already
  // there: Fast DDS 2.9 does not answer a new participant's announcement with its own, and
  // ignores the endpoints of a participant it has not had an announcement from. With the
  // default period (3 s) a Fast DDS plant met a controller started 0.3 s before it up to 3 s
  // late, in 5 of 6 tries (a hot standby that is not a standby yet, or a stronger primary
  // arriving mid-run); Cyclone answers at once. A quarter-second period bounds that; it costs
  // one small DATA(p) per probed port per period.
  wire.builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(0, static_cast<std::uint32_t>(
      std::chrono::nanoseconds(kAnnouncementPeriod).count()));
  // Unicast discovery: every participant index on every peer, like Cyclone does, or the
  // ones named.
  std::vector<std::int32_t> indices = o.peer_indices;
  if (o.peer_indices.empty()) {
    for (std::int32_t i = 0; i <= o.max_participant_index; ++i) indices.push_back(i);
  }
  for (const auto& peer : o.peers) {
    for (const std::int32_t i : indices) {
      rtps::Locator_t l;
      rtps::IPLocator::setIPv4(l, peer);
      l.port = MetatrafficUnicastPort(o.domain_id, i);
      wire.builtin.initialPeersList.push_back(l);
    }
  }
  return qos;
}

dds::DomainParticipant* CreateFastParticipant(const BusOptions& o,
                                              const security::IdentityFiles* security,
                                              dds::DomainParticipantListener* listener) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* participant = nullptr;
  const auto mask = listener != nullptr ? dds::StatusMask::all() : dds::StatusMask::none();
  if (o.network == Network::kVendor) {
    // The factory has already loaded FASTRTPS_DEFAULT_PROFILES_FILE (or the default XML
    // file) when present; its default participant profile is PARTICIPANT_QOS_DEFAULT.
    // Load the XML first: until then the default QoS is the built-in one, not the profile's.
    factory->load_profiles();
    dds::DomainParticipantQos qos = factory->get_default_participant_qos();
    qos.name(ParticipantName());
    participant = factory->create_participant(o.domain_id, Secured(qos, security), listener, mask);
  } else {
    if (o.participant_index >= 0) {
      // Probed first: Fast DDS moves a locator whose port is taken to another port (its
      // "mutation"), where the peers that name this index would never look.
      if (FindFreeParticipantIndex(o.interface_address, o.domain_id, o.participant_index,
                                   o.participant_index) != o.participant_index) {
        throw BusError("Fast DDS: participant index " + std::to_string(o.participant_index) +
                       " on domain " + std::to_string(o.domain_id) + " is taken (its ports " +
                       std::to_string(MetatrafficUnicastPort(o.domain_id, o.participant_index)) +
                       "/" + std::to_string(UserUnicastPort(o.domain_id, o.participant_index)) +
                       " are busy): is another fleet running on this domain?");
      }
      participant = factory->create_participant(
          o.domain_id, Secured(ConfiguredQos(o, o.participant_index), security), listener, mask);
    }
    // Take the lowest free participant index; retry on a race with another process.
    for (std::int32_t from = 0; participant == nullptr && o.participant_index < 0;) {
      const std::int32_t index = FindFreeParticipantIndex(o.interface_address, o.domain_id,
                                                          from, o.max_participant_index);
      if (index < 0) break;
      participant = factory->create_participant(
          o.domain_id, Secured(ConfiguredQos(o, index), security), listener, mask);
      from = index + 1;
    }
  }
  if (participant == nullptr && security != nullptr) {
    // The files passed our checks, so the plugins refused something we do not check. Fast
    // DDS 2.9 says nothing about why (its security errors go only to its logging plugin).
    throw BusError("Fast DDS: the security plugins refused the files of identity '" +
                   o.security.identity + "' in " + o.security.directory);
  }
  if (participant == nullptr && o.participant_index >= 0 && o.network != Network::kVendor) {
    throw BusError("Fast DDS: no participant on domain " + std::to_string(o.domain_id) +
                   " at participant index " + std::to_string(o.participant_index));
  }
  if (participant == nullptr) {
    throw BusError("Fast DDS: no participant on domain " + std::to_string(o.domain_id) +
                   (o.network == Network::kVendor
                        ? " with the XML profile"
                        : " on " + o.interface_address + ": all participant indices 0.." +
                              std::to_string(o.max_participant_index) +
                              " busy (raise --max-participants)"));
  }
  return participant;
}

}  // namespace riderless::bus::internal
