#include "riderless/bus/bus.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "backends.h"

namespace riderless::bus {

std::int64_t MonotonicNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

DomainSnapshot Discover(const BusOptions& options, std::chrono::milliseconds listen) {
  Validate(options);
  // A secure domain shows itself only to an authenticated participant: the same checks and
  // files as CreateParticipant.
  const auto files = internal::CheckedSecurityFiles(options);
  const security::IdentityFiles* secure = files ? &*files : nullptr;
  return options.middleware == Middleware::kFastDds
             ? internal::DiscoverFastDds(options, secure, listen)
             : internal::DiscoverCyclone(options, secure, listen);
}

std::string BicyclePartition(std::uint32_t bicycle_id) {
  return "riderless/bicycle/" + std::to_string(bicycle_id);
}

WriterOptions PartitionedWriter(Partitions mode, WriterOptions o) {
  if (mode != Partitions::kPerBicycle || !o.partition.empty()) return o;
  if (!o.bicycle_id) {
    throw BusError("per-bicycle partitions (--partitions bicycle): a writer that names no "
                   "bicycle has no partition to be in (WriterOptions::bicycle_id)");
  }
  o.partition = BicyclePartition(*o.bicycle_id);
  return o;
}

ReaderFilter PartitionedReader(Partitions mode, ReaderFilter f) {
  if (mode != Partitions::kPerBicycle || !f.partition.empty()) return f;
  f.partition = f.bicycle_id ? BicyclePartition(*f.bicycle_id) : std::string(kFleetPartition);
  return f;
}

std::int32_t ReaderHistoryDepth(const TopicQos& topic, const ReaderFilter& filter) {
  if (filter.history_depth == 0) return topic.history_depth;
  if (filter.history_depth < 0 || filter.history_depth > kMaxReaderHistoryDepth) {
    throw BusError("a reader's history depth of " + std::to_string(filter.history_depth) +
                   "; give 1.." + std::to_string(kMaxReaderHistoryDepth) + " (0: the topic's)");
  }
  if (topic.max_sample_bytes > 0) {
    throw BusError("a reader of a topic with a sample size limit keeps the topic's history depth");
  }
  return filter.history_depth;
}

void ValidatePartition(const std::string& name, bool for_writer) {
  constexpr std::size_t kMax = 128;
  const char* what = for_writer ? "a writer's partition" : "a reader's partition";
  if (name.size() > kMax) {
    throw BusError(std::string(what) + " of " + std::to_string(name.size()) +
                   " characters; at most 128 (e.g. riderless/bicycle/7)");
  }
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    const bool pattern = c == '*' || c == '?';
    if (c < 0x21 || c > 0x7e || c == '[' || c == ']' || c == '\\' || (for_writer && pattern)) {
      char shown[8];  // the byte as it is if printable, else \xNN: the message stays text
      if (c >= 0x21 && c <= 0x7e) std::snprintf(shown, sizeof shown, "%c", c);
      else std::snprintf(shown, sizeof shown, "\\x%02x", c);
      throw BusError(std::string(what) + " holds '" + shown + "'; " +
                     (for_writer ? "a writer's is one literal name (no * or ?: the vendors "
                                   "disagree on a pattern against a pattern)"
                                 : "a reader's is a name or a pattern with * and ? only (Cyclone "
                                   "DDS 0.10 knows no other)") +
                     ", printable ASCII without spaces");
    }
  }
  // A pattern of stars alone matches the default partition on Cyclone DDS and not on Fast DDS.
  if (!name.empty() && name.find_first_not_of('*') == std::string::npos) {
    throw BusError(std::string(what) + " '" + name + "' matches the default partition on Cyclone "
                   "DDS and not on Fast DDS; name a prefix (e.g. riderless/bicycle/*)");
  }
}

std::string VendorName(unsigned char major, unsigned char minor) {
  // Under DDS Security a participant's GUID prefix is a hash of its identity with the first
  // bit set (DDS Security 1.1, 9.3.1.1): where the vendor id is read from the prefix (Cyclone
  // DDS 0.10's built-in topics carry no other), it is not there.
  if ((major & 0x80) != 0) return "? (secure GUID)";
  // The OMG's assigned vendor ids for the implementations one meets most.
  if (major == 0x01) {
    switch (minor) {
      case 0x01: return "RTI Connext DDS";
      case 0x02: return "OpenSplice DDS";
      case 0x03: return "OpenDDS";
      case 0x0f: return "Fast DDS";
      case 0x10: return "Cyclone DDS";
      case 0x12: return "RTI Connext DDS Micro";
      default: break;
    }
  }
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02x.%02x", major, minor);
  return buf;
}

std::unique_ptr<Participant> CreateParticipant(const BusOptions& options) {
  Validate(options);
  // Checked here again (the command line checked it too): a library user gets the same
  // refusal, and the files are checked for the vendor this participant really uses.
  const auto files = internal::CheckedSecurityFiles(options);
  const security::IdentityFiles* secure = files ? &*files : nullptr;
  switch (options.middleware) {
    case Middleware::kFastDds:
      return internal::CreateFastDdsParticipant(options, secure);
    case Middleware::kCycloneDds:
      return internal::CreateCycloneDdsParticipant(options, secure);
  }
  throw BusError("unknown middleware");
}

namespace internal {

std::string ParticipantName() {
  return std::string(program_invocation_short_name) + "[" + std::to_string(::getpid()) + "]";
}

namespace {

bool UdpPortFree(const std::string& address, std::uint16_t port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  ::inet_pton(AF_INET, address.c_str(), &sa.sin_addr);
  // No SO_REUSEADDR: the probe must fail wherever a vendor already holds the port.
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

std::int32_t FindFreeParticipantIndex(const std::string& address, std::int32_t domain,
                                      std::int32_t from, std::int32_t max_index) {
  for (std::int32_t i = from; i <= max_index; ++i) {
    if (UdpPortFree(address, MetatrafficUnicastPort(domain, i)) &&
        UdpPortFree(address, UserUnicastPort(domain, i))) {
      return i;
    }
  }
  return -1;
}

}  // namespace internal

std::string CycloneConfigXml(const BusOptions& o) {
  std::ostringstream x;
  // Multicast off and unicast peers: discovery goes only where we say. Without peers on a
  // loopback-only setup, Cyclone and Fast DDS take ~8 s to find each other (docs/vendor-facts.md).
  x << "<CycloneDDS><Domain id=\"any\"><General><Interfaces>"
    << "<NetworkInterface address=\"" << o.interface_address << "\"/>"
    << "</Interfaces><AllowMulticast>false</AllowMulticast></General>"
    << "<Discovery><ParticipantIndex>"
    << (o.participant_index < 0 ? std::string("auto") : std::to_string(o.participant_index))
    << "</ParticipantIndex>"
    << "<MaxAutoParticipantIndex>" << o.max_participant_index << "</MaxAutoParticipantIndex>"
    << "<Peers>";
  // A peer without a port is every index up to MaxAutoParticipantIndex; with one, that
  // participant's discovery port only.
  for (const auto& p : o.peers) {
    if (o.peer_indices.empty()) x << "<Peer address=\"" << p << "\"/>";
    for (const std::int32_t i : o.peer_indices) {
      x << "<Peer address=\"" << p << ":" << internal::MetatrafficUnicastPort(o.domain_id, i) << "\"/>";
    }
  }
  // No sample bigger than a gain document may be (plus its header) is ever deserialized:
  // without this Cyclone reassembles and allocates whatever a peer announces (up to 2 GiB).
  x << "</Peers></Discovery><Internal><MaxSampleSize>" << kMaxGainSampleBytes
    << "B</MaxSampleSize></Internal>";
  // Receive buffers of a quarter of the default: what a receive thread keeps between two of
  // its buffers' rollovers is resident memory (kCycloneReceiveBufferBytes).
  x << "<Sizing><ReceiveBufferSize>" << kCycloneReceiveBufferBytes
    << "B</ReceiveBufferSize></Sizing></Domain></CycloneDDS>";
  return x.str();
}
}  // namespace riderless::bus
