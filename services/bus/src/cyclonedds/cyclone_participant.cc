// The Cyclone DDS 0.10 backend of the bus.

#include <dds/dds.h>
#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <cstdlib>
#include <initializer_list>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <unordered_map>

#include "../backends.h"
#include "cyclone_plugin_dir.h"
#include "cyclone_pooled_type.h"
#include "../security_properties.h"
#include "cyclonedds/riderless.h"

namespace riderless::bus::internal {
namespace {

// ---- conversions between our messages and idlc's C structs --------------------------
// One generic conversion per pair of field types; the fields themselves come from the one
// field list of each message (RIDERLESS_BUS_FIELDS_<T>, generated from the IDL), which idlc
// keeps as the C struct's member names.

template <typename A>
void Convert(const A& from, A& to) {
  to = from;
}
template <std::size_t N, std::size_t M>
void Convert(const BoundedString<N>& from, char (&to)[M]) {
  static_assert(M == N + 1, "IDL bound and BoundedString capacity disagree");
  std::memcpy(to, from.c_str(), from.size() + 1);
}
template <std::size_t N, std::size_t M>
void Convert(const char (&from)[M], BoundedString<N>& to) {
  static_assert(M == N + 1, "IDL bound and BoundedString capacity disagree");
  to.assign(std::string_view(from, strnlen(from, N)));
}
// An unbounded string: the vendor struct borrows the buffer, for the dds_write call only.
inline void Convert(const std::string& from, char*& to) { to = const_cast<char*>(from.c_str()); }
inline void Convert(char* const& from, std::string& to) { to = from != nullptr ? from : ""; }
template <typename A, typename B>
  requires(std::is_enum_v<A> && std::is_enum_v<B>)
void Convert(const A& from, B& to) {
  to = static_cast<B>(from);
}

// An upper bound of a member's CDR bytes, its alignment padding included; 0: unbounded.
template <typename F>
struct CdrBound {
  static constexpr std::uint32_t kBytes =
      std::is_arithmetic_v<F> || std::is_enum_v<F> ? 2 * sizeof(F) : 0;
};
template <std::size_t N>
struct CdrBound<BoundedString<N>> {
  static constexpr std::uint32_t kBytes = 3 + 4 + N + 1;  // padding, length, chars, NUL
};
// The largest CDR payload of a message; 0 when a member is unbounded.
constexpr std::uint32_t MaxCdrBytes(std::initializer_list<std::uint32_t> members) {
  std::uint32_t sum = 0;
  for (std::uint32_t b : members) {
    if (b == 0) return 0;
    sum += b;
  }
  return sum;
}

template <typename T>
struct Cyclone;

#define RIDERLESS_CYCLONE_TO(f) Convert(m.f, v.f);
#define RIDERLESS_CYCLONE_FROM(f) Convert(v.f, m.f);
#define RIDERLESS_CYCLONE_BOUND(f) CdrBound<decltype(std::declval<Message>().f)>::kBytes,
#define RIDERLESS_CYCLONE_TYPE(T)                                                                 \
  template <>                                                                                     \
  struct Cyclone<T> {                                                                             \
    using Message = T;                                                                            \
    using Vendor = riderless_msg_##T;                                                             \
    static constexpr std::uint32_t kMaxCdrBytes =                                                 \
        MaxCdrBytes({RIDERLESS_BUS_FIELDS_##T(RIDERLESS_CYCLONE_BOUND)});                         \
    static const dds_topic_descriptor_t* Descriptor() { return &riderless_msg_##T##_desc; }       \
    static void ToVendor(const T& m, Vendor& v) { RIDERLESS_BUS_FIELDS_##T(RIDERLESS_CYCLONE_TO) } \
    static void FromVendor(const Vendor& v, T& m) {                                               \
      RIDERLESS_BUS_FIELDS_##T(RIDERLESS_CYCLONE_FROM)                                            \
    }                                                                                             \
  };
RIDERLESS_BUS_MESSAGES(RIDERLESS_CYCLONE_TYPE)
#undef RIDERLESS_CYCLONE_TYPE
#undef RIDERLESS_CYCLONE_BOUND
#undef RIDERLESS_CYCLONE_FROM
#undef RIDERLESS_CYCLONE_TO

// ---- entities ---------------------------------------------------------------------

void Check(dds_return_t rc, const std::string& what) {
  if (rc < 0) {
    throw BusError("Cyclone DDS: " + what + " failed: " + dds_strretcode(rc));
  }
}

// Owns a dds_entity_t; deleting an entity deletes its children.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  Entity(Entity&& o) noexcept : e_(o.e_) { o.e_ = 0; }
  Entity& operator=(Entity&& o) noexcept {
    std::swap(e_, o.e_);
    return *this;
  }
  ~Entity() {
    if (e_ > 0) dds_delete(e_);
  }
  dds_entity_t get() const { return e_; }

 private:
  dds_entity_t e_ = 0;
};

dds_qos_t* MakeQos(const TopicQos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                               : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(qos, q.durability == Durability::kTransientLocal
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.history_depth);
  if (q.deadline.count() > 0) dds_qset_deadline(qos, q.deadline.count());
  dds_qset_ownership(qos, q.exclusive_ownership ? DDS_OWNERSHIP_EXCLUSIVE : DDS_OWNERSHIP_SHARED);
  // Plain CDR only: Fast DDS 2.9 never delivers XCDR2 from Cyclone (docs/vendor-facts.md).
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, xcdr1);
  return qos;
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

template <typename T>
class CycloneWriter final : public Writer<T> {
 public:
  // `parent`: the participant (the default partition) or a publisher of one partition.
  CycloneWriter(dds_entity_t parent, dds_entity_t topic, const WriterOptions& o) {
    QosPtr qos(MakeQos(Topic<T>::kSpec.qos));
    dds_qset_ownership_strength(qos.get(), o.ownership_strength);
    const auto lease = Topic<T>::kSpec.qos.writer_liveliness_lease;
    if (lease.count() > 0) dds_qset_liveliness(qos.get(), DDS_LIVELINESS_MANUAL_BY_TOPIC, lease.count());
    dds_entity_t w = dds_create_writer(parent, topic, qos.get(), nullptr);
    Check(w, "creating the writer of " + std::string(Topic<T>::kSpec.name));
    writer_ = Entity(w);
  }
  bool Write(const T& sample) override {
    Cyclone<T>::ToVendor(sample, vendor_);
    return dds_write(writer_.get(), &vendor_) == DDS_RETCODE_OK;
  }
  WriterStatus Status() override {
    WriterStatus s;
    dds_publication_matched_status_t pm{};
    if (dds_get_publication_matched_status(writer_.get(), &pm) == DDS_RETCODE_OK) {
      s.matched_readers = static_cast<std::int32_t>(pm.current_count);
    }
    dds_offered_deadline_missed_status_t dm{};
    if (dds_get_offered_deadline_missed_status(writer_.get(), &dm) == DDS_RETCODE_OK) {
      s.offered_deadline_missed = dm.total_count;
    }
    return s;
  }

 private:
  Entity writer_;
  typename Cyclone<T>::Vendor vendor_{};
};

// A matched writer as this reader knows it.
struct Publication {
  WriterId writer;
  std::int32_t strength = 0;
};

// Cyclone names a sample's writer by a local instance handle; its GUID and strength come from
// the matched-publication data, which allocates. So each writer is looked up once (by Take,
// or ahead of it by Resolve() on a thread of the reader's own) and kept here; Take reads the
// table without locks. A writer no longer matched gives up its entry first, so a churn of
// short-lived writers does not push out the ones that stay (the plant's controllers).
class PublicationTable {
 public:
  static constexpr std::size_t kCapacity = 32;

  // Lock-free; an empty Publication when `handle` is not in the table.
  const Publication& Peek(dds_instance_handle_t handle) const {
    for (const Entry& e : entries_) {
      if (e.handle.load(std::memory_order_acquire) == handle && handle != 0) return e.pub;
    }
    return unknown_;
  }
  // Peek, or look it up now (one allocation per new writer).
  const Publication& Find(dds_entity_t reader, dds_instance_handle_t handle) {
    const Publication& p = Peek(handle);
    if (&p != &unknown_ || handle == 0) return p;
    return Insert(reader, handle);
  }
  // Forgets the writers not matched any more and names every one matched now.
  void Resolve(dds_entity_t reader) {
    std::array<dds_instance_handle_t, 4 * kCapacity> matched{};
    const dds_return_t got = dds_get_matched_publications(reader, matched.data(), matched.size());
    if (got < 0) return;
    const auto n = std::min<std::size_t>(static_cast<std::size_t>(got), matched.size());
    {
      std::lock_guard lock(mutex_);
      for (Entry& e : entries_) {
        const dds_instance_handle_t h = e.handle.load(std::memory_order_relaxed);
        if (h != 0 && std::find(matched.begin(), matched.begin() + n, h) == matched.begin() + n) {
          e.handle.store(0, std::memory_order_release);
        }
      }
    }
    for (std::size_t i = 0; i < n && i < kCapacity; ++i) Find(reader, matched[i]);
  }

 private:
  struct Entry {
    std::atomic<dds_instance_handle_t> handle{0};
    Publication pub;
  };
  const Publication& Insert(dds_entity_t reader, dds_instance_handle_t handle) {
    std::lock_guard lock(mutex_);
    if (const Publication& p = Peek(handle); &p != &unknown_) return p;
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, handle);
    if (ep == nullptr) return unknown_;  // gone already
    Entry* e = nullptr;  // a free entry, else the oldest
    for (Entry& f : entries_) {
      if (f.handle.load(std::memory_order_relaxed) == 0) {
        e = &f;
        break;
      }
    }
    if (e == nullptr) e = &entries_[next_++ % kCapacity];
    e->handle.store(0, std::memory_order_release);
    std::memcpy(e->pub.writer.guid.data(), ep->key.v, 16);
    int32_t strength = 0;
    if (ep->qos != nullptr && dds_qget_ownership_strength(ep->qos, &strength)) {
      e->pub.strength = strength;
    } else {
      e->pub.strength = 0;
    }
    dds_builtintopic_free_endpoint(ep);
    e->handle.store(handle, std::memory_order_release);
    return e->pub;
  }

  std::array<Entry, kCapacity> entries_;
  std::size_t next_ = 0;
  std::mutex mutex_;
  Publication unknown_;
};

template <typename T>
class CycloneReader final : public Reader<T> {
 public:
  // `parent`: the participant (the default partition) or a subscriber of the reader's.
  CycloneReader(dds_entity_t participant, dds_entity_t parent, dds_entity_t topic,
                const ReaderFilter& filter)
      : filter_{filter.bicycle_id.value_or(0)} {
    if (filter.bicycle_id) {
      // A topic entity of this reader's own carries the filter (Cyclone filters per topic
      // entity, in the receive path, before the reader's cache).
      const std::string name(Topic<T>::kSpec.name);
      dds_entity_t t =
          dds_create_topic(participant, Cyclone<T>::Descriptor(), name.c_str(), nullptr, nullptr);
      Check(t, "creating a filtered topic entity for " + std::string(Topic<T>::kSpec.name));
      own_topic_ = Entity(t);
      dds_topic_filter f{};
      f.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
      f.f.sample_arg = &CycloneReader::Accepts;
      f.arg = &filter_;
      Check(dds_set_topic_filter_extended(t, &f),
            "setting the bicycle filter on " + std::string(Topic<T>::kSpec.name));
      topic = t;
    }
    QosPtr qos(MakeQos(Topic<T>::kSpec.qos));
    const std::int32_t depth = ReaderHistoryDepth(Topic<T>::kSpec.qos, filter);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
    if (!filter.request_deadline) dds_qset_deadline(qos.get(), DDS_INFINITY);
    // Instances as on Fast DDS (topics.h), on best-effort readers only: there a sample for an
    // instance past the limit is dropped, where a reliable Cyclone 0.10 reader's refusal is
    // retried by the receive thread until it is taken (ddsi_deliver_locally.c), stalling
    // every topic of the process; those keep Cyclone's default, no limit.
    if (Topic<T>::kSpec.qos.reliability == Reliability::kBestEffort) {
      dds_qset_resource_limits(qos.get(), kMaxReaderInstances * depth, kMaxReaderInstances, depth);
    }
    dds_entity_t r = dds_create_reader(parent, topic, qos.get(), nullptr);
    Check(r, "creating the reader of " + std::string(Topic<T>::kSpec.name));
    reader_ = Entity(r);
    dds_entity_t cond = dds_create_readcondition(r, DDS_ANY_STATE);
    Check(cond, "creating a read condition");
    dds_entity_t ws = dds_create_waitset(participant);
    Check(ws, "creating a waitset");
    waitset_ = Entity(ws);
    Check(dds_waitset_attach(ws, cond, 0), "attaching the read condition");
    name_ahead_ = filter.name_writers_ahead;
    if (filter.name_writers_ahead) {
      // Name each writer as it matches, on a thread of the reader's own: the lookup allocates
      // and takes the reader's lock, which Take, on the real-time thread, must not.
      resolver_ = std::thread([this] { ResolveWriters(); });
    }
  }
  ~CycloneReader() override {
    stop_.store(true);
    if (resolver_.joinable()) resolver_.join();
  }
  bool Take(T& out) override {
    SampleInfo ignored;
    return Take(out, ignored);
  }
  bool Take(T& out, SampleInfo& si) override {
    // Loaned samples: Cyclone keeps the loan buffer, so a steady state allocates nothing.
    for (;;) {
      void* samples[1] = {nullptr};
      dds_sample_info_t info;
      const dds_return_t n = dds_take(reader_.get(), samples, &info, 1, 1);
      if (n <= 0) return false;
      const bool valid = info.valid_data;
      if (valid) {
        Cyclone<T>::FromVendor(*static_cast<const typename Cyclone<T>::Vendor*>(samples[0]),
                               out);
        // With writers named ahead, Take only looks (a writer not named yet is unknown for a
        // moment: the resolver names it within 5 ms of its match), so that a churn
        // of new writers puts no lookup, allocation or lock on the taking (real-time) thread.
        const Publication& pub = name_ahead_ ? writers_.Peek(info.publication_handle)
                                             : writers_.Find(reader_.get(), info.publication_handle);
        si.writer = pub.writer;
        si.ownership_strength.reset();
        if (pub.writer.known()) si.ownership_strength = pub.strength;
      }
      dds_return_loan(reader_.get(), samples, n);
      if (valid) return true;  // else a dispose/unregister notification: skip it
    }
  }
  bool Wait(std::chrono::nanoseconds timeout) override {
    return dds_waitset_wait(waitset_.get(), nullptr, 0, timeout.count()) > 0;
  }
  ReaderStatus Status() override {
    writers_.Resolve(reader_.get());
    dds_subscription_matched_status_t sm{};
    if (dds_get_subscription_matched_status(reader_.get(), &sm) == DDS_RETCODE_OK) {
      status_.matched_writers = static_cast<std::int32_t>(sm.current_count);
    }
    dds_liveliness_changed_status_t lc{};
    if (dds_get_liveliness_changed_status(reader_.get(), &lc) == DDS_RETCODE_OK) {
      status_.alive_writers = static_cast<std::int32_t>(lc.alive_count);
      status_.liveliness_changes += static_cast<std::uint64_t>(std::abs(lc.alive_count_change)) +
                                    static_cast<std::uint64_t>(std::abs(lc.not_alive_count_change));
    }
    dds_requested_deadline_missed_status_t dm{};
    if (dds_get_requested_deadline_missed_status(reader_.get(), &dm) == DDS_RETCODE_OK) {
      status_.requested_deadline_missed = dm.total_count;
    }
    dds_sample_lost_status_t sl{};
    if (dds_get_sample_lost_status(reader_.get(), &sl) == DDS_RETCODE_OK) {
      status_.samples_lost = sl.total_count;
    }
    dds_sample_rejected_status_t sr{};
    if (dds_get_sample_rejected_status(reader_.get(), &sr) == DDS_RETCODE_OK) {
      status_.samples_rejected = sr.total_count;
    }
    return status_;
  }

 private:
  struct FilterArg {
    std::uint32_t bicycle_id;
  };
  static bool Accepts(const void* sample, void* arg) {
    const auto* f = static_cast<const FilterArg*>(arg);
    return static_cast<const typename Cyclone<T>::Vendor*>(sample)->bicycle_id == f->bicycle_id;
  }

  void ResolveWriters() {
    while (!stop_.load()) {
      uint32_t status = 0;
      dds_take_status(reader_.get(), &status, DDS_SUBSCRIPTION_MATCHED_STATUS);
      writers_.Resolve(reader_.get());
      std::this_thread::sleep_for(std::chrono::milliseconds(status != 0 ? 1 : 5));
    }
  }

  PublicationTable writers_;
  FilterArg filter_;  // the filter's argument: lives as long as the reader
  std::atomic<bool> stop_{false};
  bool name_ahead_ = false;
  std::thread resolver_;  // last: joined in the destructor, before anything goes
  Entity own_topic_;  // declared first: deleted after the reader that uses it
  Entity reader_;     // declared before the waitset so the waitset goes first
  Entity waitset_;
  ReaderStatus status_;
};

class CycloneParticipant final : public Participant {
 public:
  CycloneParticipant(const BusOptions& o, const security::IdentityFiles* security)
      : Participant(o) {
    EnsureCycloneDomain(o);
    participant_ = Entity(CreateCycloneParticipantEntity(o, security));
  }

 protected:
#define RIDERLESS_CYCLONE_DEFINE(T)                                                   \
  std::unique_ptr<Writer<T>> DoCreateWriter(const T*, const WriterOptions& o) override { \
    return std::make_unique<CycloneWriter<T>>(GroupFor(o.partition, true), WriterTopicFor<T>(), o); \
  }                                                                                   \
  std::unique_ptr<Reader<T>> DoCreateReader(const T*, const ReaderFilter& f) override { \
    return std::make_unique<CycloneReader<T>>(participant_.get(), GroupFor(f.partition, false), \
                                              TopicFor<T>(), f);                      \
  }
  RIDERLESS_BUS_MESSAGES(RIDERLESS_CYCLONE_DEFINE)
#undef RIDERLESS_CYCLONE_DEFINE

 private:
  // The participant for the default partition (its implicit publisher and subscriber, as
  // before partitions), else this partition's publisher or subscriber, made once.
  dds_entity_t GroupFor(const std::string& partition, bool for_writer) {
    ValidatePartition(partition, for_writer);
    if (partition.empty()) return participant_.get();
    auto& groups = for_writer ? publishers_ : subscribers_;
    if (auto it = groups.find(partition); it != groups.end()) return it->second;
    QosPtr qos(dds_create_qos());
    dds_qset_partition1(qos.get(), partition.c_str());
    const dds_entity_t g = for_writer ? dds_create_publisher(participant_.get(), qos.get(), nullptr)
                                      : dds_create_subscriber(participant_.get(), qos.get(), nullptr);
    Check(g, std::string("creating the ") + (for_writer ? "publisher" : "subscriber") +
                 " of partition " + partition);
    groups.emplace(partition, g);
    return g;
  }

  template <typename T>
  dds_entity_t TopicFor() {
    const std::string name(Topic<T>::kSpec.name);
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    dds_entity_t t =
        dds_create_topic(participant_.get(), Cyclone<T>::Descriptor(), name.c_str(), nullptr,
                         nullptr);
    Check(t, "creating topic " + name);
    topics_.emplace(name, t);
    return t;
  }

  // The State's writer writes through a topic entity of the pooled type
  // (cyclone_pooled_type.h), so that its write allocates nothing. Only the State's: it was the
  // message over Cyclone's 128-byte start while it carried strings (~90 bytes since they moved
  // to the PlantStatus; pooled still, so that a field added to it cannot bring the allocation
  // back), and a Command with the shipped schedule's id is ~104 bytes and allocates nothing on
  // Cyclone's own type. The PlantStatus is written off the loop. Commands through it are not shown
  // safe: with the freeze test counting a failover after a machine stall as one
  // (tests/ownership_test.cc), 20 of 20 runs passed with only the State pooled, but with the
  // Commands pooled too one Cyclone plant of 15 switched writers outside a stall and one Fast
  // DDS plant of 15 took the primary for a foreign writer and fell (22 December). Cause not
  // found; the Commands stay on Cyclone's own type.
  template <typename T>
  dds_entity_t WriterTopicFor() {
    if constexpr (!std::is_same_v<T, State> || Cyclone<T>::kMaxCdrBytes == 0) {
      return TopicFor<T>();
    } else {
      const std::string name(Topic<T>::kSpec.name);
      if (auto it = writer_topics_.find(name); it != writer_topics_.end()) return it->second;
      dds_entity_t t = CreatePooledWriterTopic(participant_.get(), Cyclone<T>::Descriptor(),
                                               name.c_str(), Cyclone<T>::kMaxCdrBytes);
      if (t == 0) return TopicFor<T>();
      Check(t, "creating the writers' topic " + name);
      writer_topics_.emplace(name, t);
      return t;
    }
  }

  Entity participant_;
  std::unordered_map<std::string, dds_entity_t> topics_;         // children of participant_
  std::unordered_map<std::string, dds_entity_t> writer_topics_;  // likewise
  std::unordered_map<std::string, dds_entity_t> publishers_, subscribers_;  // by partition; likewise
};

}  // namespace

namespace {
// A domain made by dds_create_domain outlives its participants: its receive threads go on
// taking (and, secured, decrypting) packets until the process exits. Left to run then, they
// met OpenSSL's own clean-up at exit (libcrypto's destructor frees its tables while a thread
// is in EVP_CipherInit_ex): a secure controller died of SIGSEGV or heap corruption in about
// one exit in four while its plant still sent. Handlers registered with atexit run before the
// libraries' destructors, so Cyclone is shut down first.
void ShutDownCycloneAtExit() { dds_delete(DDS_CYCLONEDDS_HANDLE); }
}  // namespace

// Cyclone reads a domain's configuration once per process, when the domain is created; a
// process may hold several participants on one domain (tests do), so create it once.
std::int32_t EnsureCycloneDomain(const BusOptions& o) {
  static std::mutex mutex;
  static std::unordered_map<std::int32_t, dds_entity_t> domains;
  std::lock_guard lock(mutex);
  if (auto it = domains.find(o.domain_id); it != domains.end()) return it->second;
  static const bool registered = std::atexit(ShutDownCycloneAtExit) == 0;
  (void)registered;
  dds_entity_t d = 0;
  if (o.network == Network::kConfigured) {
    // Cyclone reads a list of sources, each adding to and overriding the ones before: the
    // user's RIDERLESS_CYCLONEDDS_URI after ours, so that a trace (or a setting tried on
    // purpose) reaches a configured process. Not CYCLONEDDS_URI itself: a shell that exports
    // it for other Cyclone programs would change every service's network unasked.
    std::string xml = CycloneConfigXml(o);
    const char* extra = std::getenv(kCycloneExtraConfigVariable);
    const bool merged = extra != nullptr && *extra != '\0';
    if (merged) xml += std::string(",") + extra;
    d = dds_create_domain(static_cast<dds_domainid_t>(o.domain_id), xml.c_str());
    Check(d, "creating domain " + std::to_string(o.domain_id) + " on " + o.interface_address +
                 (merged ? std::string(" with ") + kCycloneExtraConfigVariable + " (its XML?)" : ""));
  }
  domains.emplace(o.domain_id, d);
  return d;
}

std::int32_t CreateCycloneParticipantEntity(const BusOptions& o,
                                            const security::IdentityFiles* security) {
  QosPtr qos(dds_create_qos());
  dds_qset_entity_name(qos.get(), ParticipantName().c_str());
  if (security != nullptr) {
    for (const auto& [name, value] : CycloneDdsSecurityProperties(*security, CyclonePluginDir())) {
      dds_qset_prop(qos.get(), name.c_str(), value.c_str());
    }
  }
  const dds_entity_t p =
      dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), qos.get(), nullptr);
  if (p < 0 && security != nullptr) {
    // The files passed our checks, so the plugins refused something we do not check.
    throw BusError("Cyclone DDS: the security plugins refused the files of identity '" +
                   o.security.identity + "' in " + o.security.directory + ": " +
                   dds_strretcode(p) +
                   " (the reason is in Cyclone's trace: " + kCycloneExtraConfigVariable +
                   "='<Tracing><Verbosity>finest</Verbosity><OutputFile>cdds.log</OutputFile>"
                   "</Tracing>')");
  }
  Check(p, "creating a participant on domain " + std::to_string(o.domain_id) +
               (o.network == Network::kVendor ? " (CYCLONEDDS_URI)" : ""));
  return p;
}

std::unique_ptr<Participant> CreateCycloneDdsParticipant(const BusOptions& options,
                                                         const security::IdentityFiles* security) {
  return std::make_unique<CycloneParticipant>(options, security);
}

}  // namespace riderless::bus::internal
