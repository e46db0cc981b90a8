#pragma once

/// @file
/// How a process joins the bus: which vendor, which domain, which network. Parsed the same
/// way by every executable (AddBusOptions), so `--middleware`, `--domain`, `--peers` and
/// `--interface` mean the same everywhere.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
}

namespace riderless::bus {

enum class Middleware : std::uint8_t { kFastDds, kCycloneDds };

std::string_view ToString(Middleware m);
/// "fastdds" | "cyclonedds"; throws std::invalid_argument naming the accepted values.
Middleware ParseMiddleware(std::string_view name);

/// Where discovery and data go.
enum class Network : std::uint8_t {
  /// Our configuration (the default): bind to `interface_address` only, multicast off,
  /// discovery by unicast to `peers` on the well-known RTPS ports of participant indices
  /// 0..max_participant_index. Out of the box that is 127.0.0.1 only.
  kConfigured,
  /// Leave the network to the vendor's own configuration: CYCLONEDDS_URI for Cyclone,
  /// FASTRTPS_DEFAULT_PROFILES_FILE / DEFAULT_FASTRTPS_PROFILES.xml for Fast DDS (or their
  /// built-in defaults, which multicast on every interface). For users who tune DDS by XML.
  kVendor,
};

/// DDS Security (authentication, access control, encryption): a deployment directory made by
/// `riderless security init` and which of its identities this process is. The directory's
/// files are checked at start (security/deployment.h); a bad one stops the process, never a
/// quiet fall back to plain DDS.
struct SecurityOptions {
  std::string directory;  ///< empty: plain DDS
  std::string identity;   ///< plant, controller, ...: the executable's role, or --identity
  /// Measuring the upstream limit only: accept a certificate whose subject sorts in the other
  /// vendor's handshake tier (mixed-vendor pairs with it fail to authenticate).
  bool allow_any_handshake_tier = false;
  /// --require-security / RIDERLESS_REQUIRE_SECURITY=1: fail closed. Without a directory the
  /// process refuses to start instead of running plain DDS (issue 27).
  bool required = false;
};

/// Where each process's endpoints are (issue 28, docs/fleet.md): in the default partition
/// (every process of this project until now, and what stock tools use), or each writer and
/// reader in its bicycle's partition `riderless/bicycle/<id>` and the readers of every bicycle
/// in `riderless/bicycle/*`, so that endpoints of other bicycles never match.
enum class Partitions { kDefault, kPerBicycle };

struct BusOptions {
  Middleware middleware = Middleware::kCycloneDds;
  /// DDS domain id. The RTPS port mapping allows 0..232 with the default port parameters.
  std::int32_t domain_id = 0;
  Network network = Network::kConfigured;
  /// Local address to bind (kConfigured). 127.0.0.1 keeps everything on this machine.
  std::string interface_address = "127.0.0.1";
  /// Unicast discovery peers (kConfigured): addresses of the hosts the other services run on.
  std::vector<std::string> peers = {"127.0.0.1"};
  /// Highest participant index probed on each peer; bounds the number of participants per
  /// host and domain (plant, controller, monitor, tools, ...).
  std::int32_t max_participant_index = 15;
  /// This participant's index (its two unicast ports); -1: the lowest free one. A fleet's
  /// services take fixed indices so that each can name the few it must discover.
  std::int32_t participant_index = -1;
  /// The participant indices discovery is sent to on each peer; empty: every one of
  /// 0..max_participant_index. A fleet's plant names its controller, standby and the monitor
  /// only, so it never meets (nor, with DDS Security, authenticates with) other bicycles'
  /// services: discovery per participant stays constant as the fleet grows (docs/fleet.md).
  /// A participant that names another still answers one that finds it (a tool, the monitor).
  std::vector<std::int32_t> peer_indices;
  Partitions partitions = Partitions::kDefault;
  SecurityOptions security;
};

inline constexpr std::int32_t kMaxDomainId = 232;
/// The highest participant index: RTPS's port numbering gives ~120 per host and domain
/// (7400 + 250 d + 10 + 2 i stays below the next domain's ports).
inline constexpr std::int32_t kMaxParticipantIndex = 119;

/// The RTPS well-known unicast ports of participant index `index` in domain `domain`
/// (DDSI-RTPS 2.x §9.6.1.1, defaults PB=7400, DG=250, PG=2, d1=10, d3=11): discovery, then
/// user data. Both vendors use them, which is what lets unicast discovery find the other one.
/// Plain ints: past 65535 a participant has no port (domain 232 above index 62).
inline constexpr int RtpsDiscoveryPort(int domain, int index) { return 7400 + 250 * domain + 10 + 2 * index; }
inline constexpr int RtpsUserPort(int domain, int index) { return RtpsDiscoveryPort(domain, index) + 1; }
inline constexpr bool HasRtpsPorts(int domain, int index) { return RtpsUserPort(domain, index) <= 65535; }

/// The default middleware: $RIDERLESS_MIDDLEWARE if set (validated), else Cyclone DDS.
Middleware DefaultMiddleware();

/// Adds --middleware, --domain, --network, --interface, --peers, --security and --identity
/// to `app`, with their environment defaults (RIDERLESS_MIDDLEWARE, RIDERLESS_DOMAIN,
/// RIDERLESS_SECURITY), and validates them. `identity` is the process's role in a secure
/// deployment (its default --identity); with --security the directory's files for it are
/// checked once parsing is done, a bad one answered like a bad option (one line, exit 2).
void AddBusOptions(CLI::App& app, BusOptions& options, std::string_view identity = "operator");

/// Checks `options.security` for `options.middleware` and `options.domain_id` (no-op when
/// plain and not required); throws security::SecurityError ("<file>: <fault>", a
/// std::invalid_argument), also when security is required and no directory is given.
void CheckSecurity(const BusOptions& options);

/// Checks ranges and addresses; throws std::invalid_argument with what and what is accepted.
void Validate(const BusOptions& options);

/// The size of one of Cyclone DDS's receive buffers (Sizing/ReceiveBufferSize; its default
/// 1 MiB). Each receive thread fills its buffer front to back with every message it keeps past
/// its own processing (all discovery messages, handed to a delivery thread) and never reuses
/// that space: when less than a chunk (ReceiveBufferChunkSize, 128 KiB) is left it allocates a
/// new buffer and frees the old one once its last message is released. A service's resident
/// memory therefore rose by up to a whole buffer between two rollovers (the monitor's 1 MB
/// sawtooth in an hour's soak, docs/failover.md), and by a whole buffer at once under --rt
/// (mlockall locks each new one in full). 256 KiB holds 128 KiB of kept messages, minutes of a
/// soak's discovery, and bounds that to a quarter; a chunk still takes the largest datagram.
inline constexpr std::size_t kCycloneReceiveBufferBytes = 256 * 1024;

/// The environment variable whose Cyclone DDS sources (XML fragments or file:// URIs, comma
/// separated, as CYCLONEDDS_URI takes them) a Network::kConfigured process adds after its own:
/// a trace, or a setting tried on purpose, which then wins over the bus's.
inline constexpr const char* kCycloneExtraConfigVariable = "RIDERLESS_CYCLONEDDS_URI";

/// Cyclone DDS's XML for Network::kConfigured (bind to the interface, multicast off, unicast
/// peers, the sample size limit, the receive buffers' size): what the bus gives Cyclone, and
/// what a tool gives Cyclone's own programs (ddsperf) so that they discover the same way.
std::string CycloneConfigXml(const BusOptions& options);

}  // namespace riderless::bus
