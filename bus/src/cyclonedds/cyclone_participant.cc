// The Cyclone DDS 0.10 backend of the bus.

#include <dds/dds.h>

#include <cstring>
#include <mutex>
#include <string>
#include <type_traits>
#include <unordered_map>

#include "../backends.h"
#include "cyclonedds/riderless.h"

namespace riderless::bus::internal {
namespace {

// ---- conversions between our messages and idlc's C structs --------------------------
// One conversion per pair of field types (the generic ones in backends.h); the fields themselves come from the one
// field list of each message (RIDERLESS_BUS_FIELDS_<T>, generated from the IDL), which idlc
// keeps as the C struct's member names.

using internal::Convert;  // the shared ones, beside this backend's own below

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

template <typename T>
struct Cyclone;

#define RIDERLESS_CYCLONE_TO(f) Convert(m.f, v.f);
#define RIDERLESS_CYCLONE_FROM(f) Convert(v.f, m.f);
#define RIDERLESS_CYCLONE_TYPE(T)                                                                 \
  template <>                                                                                     \
  struct Cyclone<T> {                                                                             \
    using Vendor = riderless_msg_##T;                                                             \
    static const dds_topic_descriptor_t* Descriptor() { return &riderless_msg_##T##_desc; }       \
    static void ToVendor(const T& m, Vendor& v) { RIDERLESS_BUS_FIELDS_##T(RIDERLESS_CYCLONE_TO) } \
    static void FromVendor(const Vendor& v, T& m) {                                               \
      RIDERLESS_BUS_FIELDS_##T(RIDERLESS_CYCLONE_FROM)                                            \
    }                                                                                             \
  };
RIDERLESS_BUS_MESSAGES(RIDERLESS_CYCLONE_TYPE)
#undef RIDERLESS_CYCLONE_TYPE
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
  // Plain CDR only: Fast DDS 2.9 never delivers XCDR2 from Cyclone (dds-notes.md).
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
  CycloneWriter(dds_entity_t participant, dds_entity_t topic) {
    QosPtr qos(MakeQos(Topic<T>::kSpec.qos));
    dds_entity_t w = dds_create_writer(participant, topic, qos.get(), nullptr);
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

template <typename T>
class CycloneReader final : public Reader<T> {
 public:
  CycloneReader(dds_entity_t participant, dds_entity_t topic, const ReaderFilter& filter) {
    if (filter.bicycle_id) {
      // A topic entity of this reader's own carries the filter (Cyclone filters per topic
      // entity, in the receive path, before the reader's cache).
      bicycle_id_ = *filter.bicycle_id;
      const std::string name(Topic<T>::kSpec.name);
      dds_entity_t t =
          dds_create_topic(participant, Cyclone<T>::Descriptor(), name.c_str(), nullptr, nullptr);
      Check(t, "creating a filtered topic entity for " + std::string(Topic<T>::kSpec.name));
      own_topic_ = Entity(t);
      dds_topic_filter f{};
      f.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
      f.f.sample_arg = &CycloneReader::IsOurBicycle;
      f.arg = &bicycle_id_;
      Check(dds_set_topic_filter_extended(t, &f),
            "setting the bicycle filter on " + std::string(Topic<T>::kSpec.name));
      topic = t;
    }
    QosPtr qos(MakeQos(Topic<T>::kSpec.qos));
    dds_entity_t r = dds_create_reader(participant, topic, qos.get(), nullptr);
    Check(r, "creating the reader of " + std::string(Topic<T>::kSpec.name));
    reader_ = Entity(r);
    dds_entity_t cond = dds_create_readcondition(r, DDS_ANY_STATE);
    Check(cond, "creating a read condition");
    dds_entity_t ws = dds_create_waitset(participant);
    Check(ws, "creating a waitset");
    waitset_ = Entity(ws);
    Check(dds_waitset_attach(ws, cond, 0), "attaching the read condition");
  }
  bool Take(T& out) override {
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
      }
      dds_return_loan(reader_.get(), samples, n);
      if (valid) return true;  // else a dispose/unregister notification: skip it
    }
  }
  bool Wait(std::chrono::nanoseconds timeout) override {
    return dds_waitset_wait(waitset_.get(), nullptr, 0, timeout.count()) > 0;
  }
  ReaderStatus Status() override {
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
  static bool IsOurBicycle(const void* sample, void* arg) {
    return static_cast<const typename Cyclone<T>::Vendor*>(sample)->bicycle_id ==
           *static_cast<const std::uint32_t*>(arg);
  }

  std::uint32_t bicycle_id_ = 0;  // the filter's argument: lives as long as the reader
  Entity own_topic_;  // declared first: deleted after the reader that uses it
  Entity reader_;     // declared before the waitset so the waitset goes first
  Entity waitset_;
  ReaderStatus status_;
};

// Cyclone reads a domain's configuration once per process, when the domain is created; a
// process may hold several participants on one domain (tests do), so create it once.
dds_entity_t EnsureDomain(const BusOptions& o) {
  static std::mutex mutex;
  static std::unordered_map<std::int32_t, dds_entity_t> domains;
  std::lock_guard lock(mutex);
  if (auto it = domains.find(o.domain_id); it != domains.end()) return it->second;
  dds_entity_t d = 0;
  if (o.network == Network::kConfigured) {
    const std::string xml = bus::CycloneConfigXml(o);
    d = dds_create_domain(static_cast<dds_domainid_t>(o.domain_id), xml.c_str());
    Check(d, "creating domain " + std::to_string(o.domain_id) + " on " + o.interface_address);
  }
  domains.emplace(o.domain_id, d);
  return d;
}

class CycloneParticipant final : public Participant {
 public:
  explicit CycloneParticipant(const BusOptions& o) : Participant(o) {
    EnsureDomain(o);
    dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), nullptr,
                                            nullptr);
    Check(p, "creating a participant on domain " + std::to_string(o.domain_id) +
                 (o.network == Network::kVendor ? " (CYCLONEDDS_URI)" : ""));
    participant_ = Entity(p);
  }

 protected:
#define RIDERLESS_CYCLONE_DEFINE(T)                                                   \
  std::unique_ptr<Writer<T>> DoCreateWriter(const T*) override {                      \
    return std::make_unique<CycloneWriter<T>>(participant_.get(), TopicFor<T>());     \
  }                                                                                   \
  std::unique_ptr<Reader<T>> DoCreateReader(const T*, const ReaderFilter& f) override { \
    return std::make_unique<CycloneReader<T>>(participant_.get(), TopicFor<T>(), f);   \
  }
  RIDERLESS_BUS_MESSAGES(RIDERLESS_CYCLONE_DEFINE)
#undef RIDERLESS_CYCLONE_DEFINE

 private:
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

  Entity participant_;
  std::unordered_map<std::string, dds_entity_t> topics_;  // children of participant_
};

}  // namespace

std::unique_ptr<Participant> CreateCycloneDdsParticipant(const BusOptions& options) {
  return std::make_unique<CycloneParticipant>(options);
}

}  // namespace riderless::bus::internal
