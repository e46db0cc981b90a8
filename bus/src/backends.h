#pragma once

// Private to bus/: the two vendor backends and what they share.

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>

#include "riderless/bus/bus.h"

namespace riderless::bus::internal {

// The conversions both backends share, for the members the vendors' types hold as ours do
// (numbers, booleans, std::string) and for enums (the same enumerators in the same order);
// each backend adds its own for strings.
template <typename A>
void Convert(const A& from, A& to) {
  to = from;
}
template <typename A, typename B>
  requires(std::is_enum_v<A> && std::is_enum_v<B>)
void Convert(const A& from, B& to) {
  to = static_cast<B>(from);
}

std::unique_ptr<Participant> CreateFastDdsParticipant(const BusOptions& options);
std::unique_ptr<Participant> CreateCycloneDdsParticipant(const BusOptions& options);

// RTPS well-known ports (DDSI-RTPS 2.x §9.6.1.1, defaults PB=7400, DG=250, PG=2, d1=10,
// d3=11). Both vendors use them, which is what lets unicast discovery find the other one.
inline std::uint16_t MetatrafficUnicastPort(std::int32_t domain, std::int32_t index) {
  return static_cast<std::uint16_t>(7400 + 250 * domain + 10 + 2 * index);
}
inline std::uint16_t UserUnicastPort(std::int32_t domain, std::int32_t index) {
  return static_cast<std::uint16_t>(7400 + 250 * domain + 11 + 2 * index);
}

// The lowest participant index >= `from` whose two unicast ports are free on `address`,
// or -1 if none up to `max_index`. Probed by binding, as the vendors themselves do.
std::int32_t FindFreeParticipantIndex(const std::string& address, std::int32_t domain,
                                      std::int32_t from, std::int32_t max_index);


}  // namespace riderless::bus::internal
