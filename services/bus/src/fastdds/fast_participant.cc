// The Fast DDS 2.9 backend of the bus.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>

#include "../backends.h"
#include "../security_properties.h"
#include "fast_participant.h"
#include "fastdds/riderless.h"
#include "fastdds/riderlessPubSubTypes.h"

namespace riderless::bus::internal {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::fixed_string;

// ---- conversions between our messages and fastddsgen's classes ---------------------
// One generic conversion per pair of field types; the fields themselves come from the one
// field list of each message (RIDERLESS_BUS_FIELDS_<T>, generated from the IDL). fastddsgen
// names each member's accessor after the IDL member, so v.f() is the vendor side of m.f.

template <typename A>
void Convert(const A& from, A& to) {
  to = from;
}
template <std::size_t N>
void Convert(const BoundedString<N>& from, fixed_string<N>& to) {
  to = from.c_str();
}
template <std::size_t N>
void Convert(const fixed_string<N>& from, BoundedString<N>& to) {
  to.assign(std::string_view(from.c_str(), strnlen(from.c_str(), N)));
}
template <typename A, typename B>
  requires(std::is_enum_v<A> && std::is_enum_v<B>)
void Convert(const A& from, B& to) {
  to = static_cast<B>(from);
}

template <typename T>
struct Fast;

#define RIDERLESS_FAST_TO(f) Convert(m.f, v.f());
#define RIDERLESS_FAST_FROM(f) Convert(v.f(), m.f);
#define RIDERLESS_FAST_TYPE(T)                                                               \
  template <>                                                                                \
  struct Fast<T> {                                                                           \
    using Vendor = riderless::msg::T;                                                        \
    using PubSub = riderless::msg::T##PubSubType;                                            \
    static void ToVendor(const T& m, Vendor& v) { RIDERLESS_BUS_FIELDS_##T(RIDERLESS_FAST_TO) } \
    static void FromVendor(const Vendor& v, T& m) {                                          \
      RIDERLESS_BUS_FIELDS_##T(RIDERLESS_FAST_FROM)                                          \
    }                                                                                        \
  };
RIDERLESS_BUS_MESSAGES(RIDERLESS_FAST_TYPE)
#undef RIDERLESS_FAST_TYPE
#undef RIDERLESS_FAST_FROM
#undef RIDERLESS_FAST_TO

// ---- QoS from the one table ----------------------------------------------------------

Duration_t ToDuration(std::chrono::nanoseconds ns) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(ns);
  return Duration_t(static_cast<std::int32_t>(s.count()),
                    static_cast<std::uint32_t>((ns - s).count()));
}

template <typename Qos>
void ApplyCommon(const TopicQos& q, Qos& qos) {
  qos.reliability().kind = q.reliability == Reliability::kReliable
                               ? dds::RELIABLE_RELIABILITY_QOS
                               : dds::BEST_EFFORT_RELIABILITY_QOS;
  // Explicit: Fast DDS's default writer durability is TRANSIENT_LOCAL (docs/vendor-facts.md).
  qos.durability().kind = q.durability == Durability::kTransientLocal
                              ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                              : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.history_depth;
  if (q.deadline.count() > 0) qos.deadline().period = ToDuration(q.deadline);
  qos.ownership().kind =
      q.exclusive_ownership ? dds::EXCLUSIVE_OWNERSHIP_QOS : dds::SHARED_OWNERSHIP_QOS;
  // Our transports are UDP only; data sharing would bypass them between Fast processes.
  qos.data_sharing().off();
}

// A bounded topic's reader keeps this many samples at most (ReaderQos): the gains topic's
// keep-last 1 for a few bicycles; a hostile writer of many bicycles' instances is refused
// slots beyond them rather than given memory.
constexpr std::int32_t kBoundedReaderSamples = 8;

dds::DataWriterQos WriterQos(const TopicQos& q, const WriterOptions& o) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  ApplyCommon(q, qos);
  qos.ownership_strength().value = static_cast<std::uint32_t>(o.ownership_strength);
  if (q.writer_liveliness_lease.count() > 0) {
    qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = ToDuration(q.writer_liveliness_lease);
  }
  if (q.heartbeat_period.count() > 0) {
    qos.reliable_writer_qos().times.heartbeatPeriod = ToDuration(q.heartbeat_period);
  }
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  // A bounded topic's type size is its largest sample (TopicFor): allocated per sample as
  // written, not preallocated at that size for every slot of the history.
  if (q.max_sample_bytes > 0) {
    qos.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  }
  // Plain CDR (XCDR1), as Cyclone is told too.
  qos.representation().m_value.assign({dds::XCDR_DATA_REPRESENTATION});
  return qos;
}

dds::DataReaderQos ReaderQos(const TopicQos& q, const ReaderFilter& filter) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  ApplyCommon(q, qos);
  const std::int32_t depth = ReaderHistoryDepth(q, filter);
  qos.history().depth = depth;
  if (!filter.request_deadline) qos.deadline() = dds::DeadlineQosPolicy();  // infinite
  // Fast DDS keeps 10 instances by default and reuses one only once its writers are gone
  // (DataReaderHistory::find_key): a fleet's monitor of twelve lost three bicycles to it. A
  // sample refused for want of an instance is dropped (reliable: marked irrelevant).
  qos.resource_limits().max_instances = kMaxReaderInstances;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().max_samples = kMaxReaderInstances * depth;
  qos.type_consistency().representation.m_value.assign({dds::XCDR_DATA_REPRESENTATION});
  if (q.writer_liveliness_lease.count() > 0) {
    qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = ToDuration(q.writer_liveliness_lease);
  }
  if (q.max_sample_bytes > 0) {
    // Fast DDS 2.9 takes no size limit for a reader, but a preallocated payload pool gives
    // every sample exactly the type's size (TopicFor sets it to the limit), and a DATA or
    // DATA_FRAG announcing more is released on receipt (StatefulReader: max_size <
    // sampleSize). So a reader holds at most max_samples payloads of the limit, one
    // allocated up front: without this it reassembles whatever size a peer announces.
    qos.endpoint().history_memory_policy = rtps::PREALLOCATED_MEMORY_MODE;
    qos.resource_limits().allocated_samples = 1;
    qos.resource_limits().max_samples = kBoundedReaderSamples;
    qos.resource_limits().max_instances = kBoundedReaderSamples;
    qos.resource_limits().max_samples_per_instance = depth;
  }
  return qos;
}

// ---- entities ----------------------------------------------------------------------

template <typename T>
class FastWriter final : public Writer<T> {
 public:
  FastWriter(dds::Publisher* publisher, dds::Topic* topic, const WriterOptions& o)
      : publisher_(publisher) {
    writer_ = publisher->create_datawriter(topic, WriterQos(Topic<T>::kSpec.qos, o));
    if (writer_ == nullptr) {
      throw BusError("Fast DDS: creating the writer of " + std::string(Topic<T>::kSpec.name) +
                     " failed");
    }
  }
  ~FastWriter() override { publisher_->delete_datawriter(writer_); }
  bool Write(const T& sample) override {
    Fast<T>::ToVendor(sample, vendor_);
    return writer_->write(&vendor_);
  }
  WriterStatus Status() override {
    WriterStatus s;
    dds::PublicationMatchedStatus pm;
    if (writer_->get_publication_matched_status(pm) == ReturnOk()) {
      s.matched_readers = pm.current_count;
    }
    dds::OfferedDeadlineMissedStatus dm;
    if (writer_->get_offered_deadline_missed_status(dm) == ReturnOk()) {
      s.offered_deadline_missed = static_cast<std::uint64_t>(dm.total_count);
    }
    return s;
  }

 private:
  static eprosima::fastrtps::types::ReturnCode_t ReturnOk() {
    return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  dds::Publisher* publisher_;
  dds::DataWriter* writer_ = nullptr;
  typename Fast<T>::Vendor vendor_;
};

// ReaderFilter's bicycle_id. Fast DDS's own SQL filter needs the types' TypeObjects
// (fastddsgen -typeobject), which would also put type information into discovery for Cyclone
// DDS 0.10 to judge; every topic type has bicycle_id as its first member, so this filter
// reads it straight from the serialized sample instead.
constexpr const char* kBicycleFilterClass = "RIDERLESS_BICYCLE_ID";

class BicycleIdFilter final : public dds::IContentFilter {
 public:
  explicit BicycleIdFilter(std::optional<std::uint32_t> id) : id_(id) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                const GUID_t&) const override {
    // The 4-byte encapsulation header (the low bit of its second byte: little endian), then
    // the first member, a 4-byte unsigned at offset 4 in every encoding of a @final struct.
    if (payload.data == nullptr || payload.length < 8) return false;
    if (id_) {
      std::uint32_t v;
      std::memcpy(&v, payload.data + 4, sizeof v);
      const bool little = (payload.data[1] & 1) != 0;
      if (little != (std::endian::native == std::endian::little)) v = __builtin_bswap32(v);
      if (v != *id_) return false;
    }
    return true;
  }

 private:
  std::optional<std::uint32_t> id_;
};

class BicycleIdFilterFactory final : public dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const dds::TopicDataType*,
                                     const char*, const ParameterSeq& parameters,
                                     dds::IContentFilter*& filter) override {
    // The expression is for people ("bicycle_id = %0"); the one parameter is the id.
    if (parameters.length() != 1 || parameters[0] == nullptr) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    char* end = nullptr;
    const unsigned long v = std::strtoul(parameters[0], &end, 10);
    if (end == parameters[0] || *end != '\0' || v > 0xFFFFFFFFul) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    const std::optional<std::uint32_t> id = static_cast<std::uint32_t>(v);
    delete static_cast<BicycleIdFilter*>(filter);  // an update replaces the old instance
    filter = new BicycleIdFilter(id);
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char*, dds::IContentFilter* filter) override {
    delete static_cast<BicycleIdFilter*>(filter);
    return ReturnCode_t::RETCODE_OK;
  }
};

// Registered on every participant (readers filter, and writers filter for readers that ask);
// one instance for the process, as it holds no state.
BicycleIdFilterFactory& TheBicycleIdFilterFactory() {
  static BicycleIdFilterFactory factory;
  return factory;
}

template <typename T>
class FastReader final : public Reader<T> {
 public:
  FastReader(dds::DomainParticipant* participant, dds::Subscriber* subscriber, dds::Topic* topic,
             const ReaderFilter& filter)
      : participant_(participant), subscriber_(subscriber) {
    // filter.name_writers_ahead needs nothing here: a sample's publication handle is its
    // writer's GUID. (Fast DDS 2.9 gives a content filter no writer identity at all:
    // FilterSampleInfo stays empty, and ignore_publication is not implemented; which writer's
    // command counts is the plant's decision, docs/arbitration.md.)
    dds::TopicDescription* description = topic;
    if (filter.bicycle_id) {
      static std::atomic<unsigned> serial{0};
      const std::string id = std::to_string(*filter.bicycle_id);
      const std::string name = std::string(Topic<T>::kSpec.name) + "/bicycle-" + id + "#" +
                               std::to_string(serial.fetch_add(1));
      filtered_ = participant->create_contentfilteredtopic(name, topic, "bicycle_id = %0", {id},
                                                           kBicycleFilterClass);
      if (filtered_ == nullptr) {
        throw BusError("Fast DDS: creating the bicycle filter on " +
                       std::string(Topic<T>::kSpec.name) + " failed");
      }
      description = filtered_;
    }
    reader_ = subscriber->create_datareader(description,
                                             ReaderQos(Topic<T>::kSpec.qos, filter));
    if (reader_ == nullptr) {
      if (filtered_ != nullptr) participant_->delete_contentfilteredtopic(filtered_);
      throw BusError("Fast DDS: creating the reader of " + std::string(Topic<T>::kSpec.name) +
                     " failed");
    }
  }
  ~FastReader() override {
    subscriber_->delete_datareader(reader_);
    if (filtered_ != nullptr) participant_->delete_contentfilteredtopic(filtered_);
  }
  bool Take(T& out) override {
    SampleInfo ignored;
    return Take(out, ignored);
  }
  bool Take(T& out, SampleInfo& info) override {
    dds::SampleInfo si;
    while (reader_->take_next_sample(&vendor_, &si) == Ok()) {
      if (si.valid_data) {
        Fast<T>::FromVendor(vendor_, out);
        // A Fast DDS instance handle of an endpoint is its GUID.
        std::memcpy(info.writer.guid.data(), si.publication_handle.value, 16);
        info.ownership_strength.reset();
        return true;
      }
    }
    return false;
  }
  bool Wait(std::chrono::nanoseconds timeout) override {
    return reader_->wait_for_unread_message(ToDuration(timeout));
  }
  ReaderStatus Status() override {
    dds::SubscriptionMatchedStatus sm;
    if (reader_->get_subscription_matched_status(sm) == Ok()) {
      status_.matched_writers = sm.current_count;
    }
    dds::LivelinessChangedStatus lc;
    if (reader_->get_liveliness_changed_status(lc) == Ok()) {
      status_.alive_writers = lc.alive_count;
      status_.liveliness_changes += static_cast<std::uint64_t>(std::abs(lc.alive_count_change)) +
                                    static_cast<std::uint64_t>(std::abs(lc.not_alive_count_change));
    }
    dds::RequestedDeadlineMissedStatus dm;
    if (reader_->get_requested_deadline_missed_status(dm) == Ok()) {
      status_.requested_deadline_missed = static_cast<std::uint64_t>(dm.total_count);
    }
    dds::SampleLostStatus sl;
    if (reader_->get_sample_lost_status(sl) == Ok()) {
      status_.samples_lost = static_cast<std::uint64_t>(sl.total_count);
    }
    dds::SampleRejectedStatus sr;
    if (reader_->get_sample_rejected_status(sr) == Ok()) {
      status_.samples_rejected = sr.total_count;
    }
    return status_;
  }

 private:
  static eprosima::fastrtps::types::ReturnCode_t Ok() {
    return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  dds::DomainParticipant* participant_;
  dds::Subscriber* subscriber_;
  dds::ContentFilteredTopic* filtered_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  typename Fast<T>::Vendor vendor_;
  ReaderStatus status_;
};

class FastParticipant final : public Participant {
 public:
  FastParticipant(const BusOptions& o, const security::IdentityFiles* security) : Participant(o) {
    participant_ = CreateFastParticipant(o, security, nullptr);
    if (participant_->register_content_filter_factory(kBicycleFilterClass,
                                                      &TheBicycleIdFilterFactory()) !=
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      throw BusError("Fast DDS: registering the bicycle filter failed");
    }
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw BusError("Fast DDS: creating the publisher/subscriber failed");
    }
  }
  ~FastParticipant() override {
    // Writers and readers must be gone by now (they are owned by the caller).
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

 protected:
#define RIDERLESS_FAST_DEFINE(T)                                                \
  std::unique_ptr<Writer<T>> DoCreateWriter(const T*, const WriterOptions& o) override { \
    return std::make_unique<FastWriter<T>>(PublisherFor(o.partition), TopicFor<T>(), o); \
  }                                                                             \
  std::unique_ptr<Reader<T>> DoCreateReader(const T*, const ReaderFilter& f) override { \
    return std::make_unique<FastReader<T>>(participant_, SubscriberFor(f.partition), TopicFor<T>(), f); \
  }
  RIDERLESS_BUS_MESSAGES(RIDERLESS_FAST_DEFINE)
#undef RIDERLESS_FAST_DEFINE

 private:
  // The default partition's publisher and subscriber (as before partitions), else this
  // partition's, made once; deleted with the participant.
  dds::Publisher* PublisherFor(const std::string& partition) {
    return GroupFor(partition, true, publisher_, publishers_, dds::PUBLISHER_QOS_DEFAULT,
                    [this](const dds::PublisherQos& q) { return participant_->create_publisher(q); });
  }
  dds::Subscriber* SubscriberFor(const std::string& partition) {
    return GroupFor(partition, false, subscriber_, subscribers_, dds::SUBSCRIBER_QOS_DEFAULT,
                    [this](const dds::SubscriberQos& q) { return participant_->create_subscriber(q); });
  }
  template <typename Group, typename Qos, typename Create>
  static Group* GroupFor(const std::string& partition, bool for_writer, Group* default_group,
                         std::unordered_map<std::string, Group*>& groups, const Qos& base,
                         Create create) {
    ValidatePartition(partition, for_writer);
    if (partition.empty()) return default_group;
    if (auto it = groups.find(partition); it != groups.end()) return it->second;
    Qos qos = base;
    qos.partition().push_back(partition.c_str());
    Group* g = create(qos);
    if (g == nullptr) {
      throw BusError(std::string("Fast DDS: creating the ") + (for_writer ? "publisher" : "subscriber") +
                     " of partition " + partition + " failed");
    }
    groups.emplace(partition, g);
    return g;
  }

  template <typename T>
  dds::Topic* TopicFor() {
    const std::string name(Topic<T>::kSpec.name);
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    dds::TypeSupport type(new typename Fast<T>::PubSub());
    if (const std::size_t max = Topic<T>::kSpec.qos.max_sample_bytes; max > 0) {
      // The size Fast DDS sizes payload pools by (ReaderQos): fastddsgen assumes 255 characters
      // for an unbounded string.
      type->m_typeSize = static_cast<std::uint32_t>(max);
    }
    // The IDL scoped name, as Cyclone's idlc also names it.
    if (type.get_type_name() != Topic<T>::kSpec.type_name) {
      throw BusError("Fast DDS: generated type name " + type.get_type_name() +
                     " differs from " + std::string(Topic<T>::kSpec.type_name));
    }
    type.register_type(participant_);
    dds::Topic* t =
        participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw BusError("Fast DDS: creating topic " + name + " failed");
    topics_.emplace(name, t);
    return t;
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::unordered_map<std::string, dds::Topic*> topics_;
  std::unordered_map<std::string, dds::Publisher*> publishers_;    // by partition
  std::unordered_map<std::string, dds::Subscriber*> subscribers_;  // by partition
};

}  // namespace

std::unique_ptr<Participant> CreateFastDdsParticipant(const BusOptions& options,
                                                      const security::IdentityFiles* security) {
  return std::make_unique<FastParticipant>(options, security);
}

}  // namespace riderless::bus::internal
